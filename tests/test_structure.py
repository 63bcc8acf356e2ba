"""The house's structure: wings by concern, the rules between them, their faces.

``sweep`` and ``kernels`` are each a few wings (subpackages, one concern each, with a face:
the ``__init__.py`` that names what other wings may use) and a few one-file rooms. The
rules below say which wing may import which; the README's Layout draws them. A test fails
on an import against the rules, on a private name imported across a wing's wall, and on
an import that bypasses a wing's face.
"""

import ast
import importlib
import re
from pathlib import Path

import kernels
import sweep

REPO = Path(__file__).resolve().parent.parent

# Who may import whom. A wing is a subpackage (``sweep.spec``) or a one-file room
# (``sweep.params``); every sweep wing may also import the kernels' face, ``kernels``, and
# ``sweep.faces`` (how a face loads its names).
SWEEP_RULES = {
    "sweep": {"*"},  # the public face: its names, each loaded from its wing when first used
    "sweep.__main__": {"sweep.cli"},
    "sweep.version": set(),
    "sweep.errors": set(),
    "sweep.faces": set(),
    "sweep.params": set(),
    "sweep.variables": {"sweep.params"},
    "sweep.spec": {"sweep.params", "sweep.variables", "sweep.errors"},
    "sweep.periodic": set(),
    "sweep.analysis": {"sweep.params", "sweep.variables", "sweep.spec", "sweep.periodic"},
    "sweep.store": {
        "sweep.params", "sweep.variables", "sweep.spec", "sweep.errors", "sweep.version",
    },
    "sweep.engine": {
        "sweep.params", "sweep.variables", "sweep.spec", "sweep.errors", "sweep.store",
        "sweep.analysis", "sweep.periodic",
    },
    "sweep.single_run": {
        "sweep.params", "sweep.variables", "sweep.spec", "sweep.errors", "sweep.store",
        "sweep.engine",
    },
    "sweep.orbits": {
        "sweep.params", "sweep.variables", "sweep.spec", "sweep.errors", "sweep.store",
        "sweep.engine", "sweep.periodic", "sweep.single_run",
    },
    "sweep.figures": {
        "sweep.params", "sweep.variables", "sweep.spec", "sweep.store", "sweep.analysis",
    },
    "sweep.cli": {"*"},
}  # fmt: skip
KERNEL_RULES = {
    "kernels": {"*"},  # the face the sweep calls, loaded name by name
    "kernels.version": set(),
    "kernels.jit": {"kernels.version"},
    "kernels.status": set(),
    "kernels.containers": set(),
    "kernels.cancel": {"kernels.jit"},
    "kernels.step": {"kernels.jit", "kernels.containers", "kernels.status"},
    "kernels.point": {"kernels.jit", "kernels.containers", "kernels.status", "kernels.cancel",
                      "kernels.step"},
    "kernels.lanes": {"kernels.jit", "kernels.containers", "kernels.status", "kernels.cancel",
                      "kernels.step", "kernels.point"},
}  # fmt: skip
RULES = {**SWEEP_RULES, **KERNEL_RULES}


def _module(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


SOURCES = {
    _module(p): p for top in ("sweep", "kernels") for p in sorted((REPO / top).rglob("*.py"))
}
PACKAGES = {m for m, p in SOURCES.items() if p.name == "__init__.py" and "." in m}


def wing_of(module: str) -> str:
    """The wing a module is in: its subpackage (``sweep.spec``), or itself (a one-file room,
    the package faces)."""
    head = ".".join(module.split(".")[:2])
    return head if head in PACKAGES else module


def _imports(path: Path):
    """(line, module, names) of every absolute import of the package's modules in ``path``,
    at its top or inside a function."""
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] in ("sweep", "kernels"):
                yield node.lineno, node.module, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] in ("sweep", "kernels"):
                    yield node.lineno, a.name, []


def _arrows():
    """(importer, its wing, the module imported, names, the wing imported, line) of every
    import between the package's modules."""
    for module, path in SOURCES.items():
        for line, target, names in _imports(path):
            # ``from sweep import params``: the module sweep.params, not the face
            # (``from kernels import status`` in the sweep is the kernels' face, which names it)
            splits = target == "sweep" or (target == "kernels" and module.startswith("kernels"))
            submodules = [n for n in names if splits and f"{target}.{n}" in SOURCES]
            for name in submodules:
                here = f"{target}.{name}"
                yield module, wing_of(module), here, [], wing_of(here), line
            names = [n for n in names if n not in submodules]
            if names or not submodules:
                yield module, wing_of(module), target, names, wing_of(target), line


def test_every_module_is_in_a_wing_the_rules_name():
    assert {wing_of(m) for m in SOURCES} == set(RULES)


def test_wings_import_only_what_the_rules_allow():
    """The arrows between wings are those of RULES: no wing reaches a wing above it."""
    wrong = []
    for module, wing, target, _, target_wing, line in _arrows():
        allowed = RULES[wing]
        if target_wing == wing or "*" in allowed:
            continue
        if wing.startswith("sweep") and target in ("kernels", "sweep.faces"):
            continue  # every sweep wing may call the kernels' face, and build its own
        if target_wing not in allowed:
            wrong.append(f"{module}:{line} imports {target} ({wing} -> {target_wing})")
    assert not wrong, wrong


def test_imports_across_wings_go_through_the_faces():
    """Another wing is imported from its face (``from sweep.store import open_sweep``), never
    from a module behind it, and only names the face exports; the sweep reaches the kernels
    through ``kernels`` alone. Inside a wing, modules import each other directly, never
    through their own face (which imports them)."""
    wrong = []
    for module, wing, target, names, target_wing, line in _arrows():
        where = f"{module}:{line}"
        if module in ("sweep", "kernels"):
            continue  # the package faces load their wings' names by table (below)
        if target_wing == wing:
            through_face = [n for n in names if f"{target}.{n}" not in SOURCES]  # not a sibling
            if target == wing and through_face and SOURCES[module].name != "__init__.py":
                wrong.append(f"{where} imports {through_face} from its own wing's face")
            continue
        if module.startswith("sweep") and target.startswith("kernels"):
            face = "kernels"
        else:
            face = target_wing
        if target != face:
            wrong.append(f"{where} imports {target}, behind the face {face}")
            continue
        room = importlib.import_module(face)  # a one-file room exports its public names
        exported = getattr(room, "__all__", [n for n in dir(room) if not n.startswith("_")])
        wrong += [
            f"{where} imports {face}.{n}, not in its face" for n in names if n not in exported
        ]
    assert not wrong, wrong


def test_no_private_name_crosses_a_wing():
    wrong = [
        f"{module}:{line} imports {target}.{name}"
        for module, wing, target, names, target_wing, line in _arrows()
        if target_wing != wing
        for name in names
        if name.startswith("_") and name != "__version__"
    ]
    assert not wrong, wrong


def test_the_faces_name_what_they_export_and_each_room_behind_them():
    """A face's ``__all__`` names exist and are unique; its docstring names each file of its
    wing, so that a reader finds a concern from the face."""
    for wing in sorted(PACKAGES):
        face = importlib.import_module(wing)
        missing = [n for n in face.__all__ if not hasattr(face, n)]
        assert not missing and len(set(face.__all__)) == len(face.__all__), (wing, missing)
        doc = face.__doc__ or ""
        folder = SOURCES[wing].parent
        unnamed = [p.name for p in sorted(folder.glob("*.py")) if p.name != "__init__.py"
                   and f"``{p.stem}``" not in doc]  # fmt: skip
        assert not unnamed, (wing, unnamed)


def test_the_package_faces_load_each_name_from_a_wing_that_exports_it():
    for face in (sweep, kernels):
        for name in face.__all__:
            assert getattr(face, name) is not None, name
    for name, wing in sweep._FACE.items():
        wing = f"sweep.{wing}"
        assert wing in RULES and name in importlib.import_module(wing).__all__, name
    for name, wing in kernels._FACE.items():
        target = importlib.import_module(wing)
        assert wing in RULES and name in getattr(target, "__all__", dir(target)), name


def test_every_kernel_takes_numba_from_the_one_door():
    """Numba is configured (the keyed cache folder, the SLP vectoriser) in ``kernels.jit``
    before any kernel is decorated: no other kernel module imports numba itself."""
    wrong = []
    for module, path in SOURCES.items():
        if not module.startswith("kernels") or module in ("kernels.jit", "kernels.version"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "numba":
                wrong.append(f"{module}:{node.lineno}")
            elif isinstance(node, ast.Import) and any(
                a.name.split(".")[0] == "numba" for a in node.names
            ):
                wrong.append(f"{module}:{node.lineno}")
    assert not wrong, wrong


def _sections(doc: Path, pattern: str) -> set[str]:
    return set(re.findall(pattern, doc.read_text(), flags=re.MULTILINE))


DOCUMENTS = ("README.md", "CHANGELOG.md")


def _prose_and_code():
    yield from (REPO / name for name in DOCUMENTS)
    yield from sorted((REPO / "docs").rglob("*.md"))
    for top in ("sweep", "kernels", "tests", "scripts", "benchmarks"):
        yield from sorted((REPO / top).rglob("*.py"))
    yield REPO / "pyproject.toml"


def test_every_citation_in_the_code_names_a_section_of_the_projects_own_documents():
    """A clone can follow "numerics §n" (docs/numerics.md) and "style §n" (docs/style.md):
    no citation points at the team's notes or at a section that is not written."""
    numerics = _sections(REPO / "docs" / "numerics.md", r"^## (\d+)\.")
    style = _sections(REPO / "docs" / "style.md", r"^(\d+)\. ")
    assert numerics >= {str(n) for n in range(1, 13)} and style == {str(n) for n in range(1, 11)}
    wrong, cited = [], 0
    for path in _prose_and_code():
        text = path.read_text()
        wrong += [f"{path.name}: {m}" for m in re.findall(r"NOTES\s*§\S*|GUIDE practice \d+", text)]
        for doc, known, pattern in (
            ("numerics", numerics, r"numerics\s+§(\d+)((?:[–,-]\s*§?\d+)*)"),
            ("style", style, r"style §(\d+)((?:[–,-]\s*§?\d+)*)"),
        ):
            for first, rest in re.findall(pattern, text):
                numbers = [first, *re.findall(r"\d+", rest)]
                cited += 1
                wrong += [f"{path.name}: {doc} §{n}" for n in numbers if n not in known]
    assert cited > 100 and not wrong, wrong


def test_nothing_points_at_a_ticket_a_clone_cannot_follow():
    """No "issue 22", "ticket 5" or "stop 34" in the code, the docs or the README: a reader
    of a clone cannot open them. History lives in CHANGELOG.md, in its own words."""
    pattern = re.compile(r"\b(issue|ticket|stop)s? #?\d+", re.IGNORECASE)
    wrong = [
        f"{path.relative_to(REPO)}:{n}: {line.strip()[:80]}"
        for path in _prose_and_code()
        if path.name != "test_structure.py"
        for n, line in enumerate(path.read_text().splitlines(), 1)
        if pattern.search(line)
    ]
    assert not wrong, wrong


def test_the_readme_layout_names_every_wing():
    """The README's Layout draws the wings and the rules between them."""
    readme = (REPO / "README.md").read_text()
    layout = readme[readme.index("## Layout") :]
    unnamed = [w for w in sorted(PACKAGES) if f"{w.replace('.', '/')}/" not in layout]
    assert not unnamed, unnamed


def test_each_map_variable_names_its_source_encoding_and_flags():
    """Each MAP_VARIABLES entry says what fills it: a ChunkOutputs field and component
    (copied by compute.from_kernel, no glue by hand) or the sweep function that computes it,
    never both; every per-point kernel output is some variable's source; its flags name a
    table, and the final state's State fields are those of kernels.containers.State."""
    from kernels import ChunkOutputs
    from kernels.containers import State
    from sweep.variables.flags import FLAG_TABLES
    from sweep.variables.maps import FROM_STATE, KERNEL_SOURCES, MAP_VARIABLES

    for name, v in MAP_VARIABLES.items():
        assert (v.kernel is None) != (v.computed_by is None), name
        if v.kernel is not None:
            assert v.kernel[0] in ChunkOutputs._fields, name
        else:
            module, _, function = v.computed_by.rpartition(".")
            assert callable(getattr(importlib.import_module(module), function)), name
        assert v.flags is None or v.flags in FLAG_TABLES, name
    per_point = ChunkOutputs._fields[: ChunkOutputs._fields.index("tips")]
    assert set(per_point) <= {field for field, _ in KERNEL_SOURCES.values()}
    assert list(FROM_STATE) == [n for n in MAP_VARIABLES if n.startswith("final_")]
    assert set(FROM_STATE.values()) <= set(State._fields)
    source = (REPO / "sweep" / "engine" / "compute.py").read_text()
    assert not any(f'result["{name}"] =' in source for name in KERNEL_SOURCES)  # no glue
    writer = (REPO / "sweep" / "store" / "writer.py").read_text()  # by entry, not by name
    assert not re.search(r"\bname (==|!=|in|not in) [\"({A-Z]", writer)


# The functions over 80 lines, each on purpose (its comment says why): the eight-lane step's
# body, whose eight-lane values ride in registers from node to node; the pool's per-lane
# bookkeeping, which cost 10-50 % of the kernel's speed cut into functions; the single-run
# step loop, read beside the eight-lane one. And the kernel functions over 8 parameters: the
# split step and its part, the step's scalar pieces, which take the step's state one value
# at a time as single_run.advance holds it (a tuple of them would be built on every event).
LONG_FUNCTIONS = {"block._rest_of_step", "pool.run_pool", "single_run.advance"}
WIDE_FUNCTIONS = {"split.split_step", "split.monolithic_part", "split.two_parts"}
SANITY_LINES = 400  # a file past it is asking to be split, by concern


def _functions(top: str):
    for path in sorted((REPO / top).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.FunctionDef):  # methods and nested functions too
                yield path, node


def test_files_functions_and_kernel_signatures_stay_within_the_house_sizes():
    """A sanity bound, not the rule that shapes the house: no source file over 400 lines, no
    function over 80 lines and no public kernel function over 8 parameters (the inline
    pieces of the step aside) but those named above."""
    long_files = [
        str(p.relative_to(REPO))
        for p in SOURCES.values()
        if len(p.read_text().splitlines()) > SANITY_LINES
    ]
    assert not long_files
    long = {
        f"{path.stem}.{f.name}"
        for top in ("sweep", "kernels")
        for path, f in _functions(top)
        if f.end_lineno - f.lineno + 1 > 80
    }
    assert long == LONG_FUNCTIONS
    wide = {
        f"{path.stem}.{f.name}"
        for path, f in _functions("kernels")
        if not f.name.startswith("_")
        and not any("inline" in ast.unparse(d) for d in f.decorator_list)
        and len(f.args.args) > 8
    }
    assert wide == WIDE_FUNCTIONS


HEAVY = ("xarray", "scipy", "numba", "matplotlib", "dask", "distributed", "netCDF4", "pandas")


def test_import_help_and_version_load_no_heavy_library():
    """``import sweep``, the command line's parser (``--help``) and ``--version`` import
    none of the libraries that take seconds to load: each is imported where it is used."""
    import subprocess
    import sys

    probe = (
        "import sys, sweep; from sweep.cli.commands import build_parser; build_parser();"
        f" print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr
    version = subprocess.run(
        [sys.executable, "-m", "sweep", "--version"], capture_output=True, text=True, check=True
    )
    assert version.stdout.strip() == f"beam-slider-sweep {sweep.__version__}"


def test_the_maps_names_are_those_the_figures_draw():
    from sweep.figures import MAP_NAMES, PLOTS

    assert tuple(PLOTS) == MAP_NAMES
