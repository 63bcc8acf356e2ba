"""The house's structure (issue 21): the user layer reaches the kernels through their face."""

import ast
import re
from pathlib import Path

import kernels

REPO = Path(__file__).resolve().parent.parent


def _kernel_imports(path: Path) -> list[tuple[int, str, list[str]]]:
    """(line, module, names) of every import of a kernels module in ``path``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "kernels":
            found.append((node.lineno, node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            found += [(node.lineno, a.name, []) for a in node.names if a.name.startswith("kernels")]
    return found


def test_the_sweep_imports_the_kernels_face_only():
    """``from kernels import …`` only, and only names the face exports: a module behind it
    can move without the user layer noticing."""
    wrong = []
    for path in sorted((REPO / "sweep").glob("*.py")):
        for line, module, names in _kernel_imports(path):
            if module != "kernels":
                wrong.append(f"{path.name}:{line} imports {module}")
            wrong += [
                f"{path.name}:{line} imports kernels.{n}, not in the face"
                for n in names
                if n not in kernels.__all__
            ]
    assert not wrong, wrong


def test_the_face_exports_what_it_names():
    missing = [name for name in kernels.__all__ if not hasattr(kernels, name)]
    assert not missing
    assert len(set(kernels.__all__)) == len(kernels.__all__)


def _sections(doc: Path, pattern: str) -> set[str]:
    return set(re.findall(pattern, doc.read_text(), flags=re.MULTILINE))


def test_every_citation_in_the_code_names_a_section_of_the_projects_own_documents():
    """A clone can follow "numerics §n" (docs/numerics.md) and "style §n" (docs/style.md):
    no citation points at the team's notes or at a section that is not written."""
    numerics = _sections(REPO / "docs" / "numerics.md", r"^## (\d+)\.")
    style = _sections(REPO / "docs" / "style.md", r"^(\d+)\. ")
    assert numerics >= {str(n) for n in range(1, 13)} and style == {str(n) for n in range(1, 11)}
    wrong, cited = [], 0
    sources = [REPO / "README.md"] + [
        p for top in ("sweep", "kernels", "tests", "scripts", "benchmarks")
        for p in (REPO / top).rglob("*.py")
    ]  # fmt: skip
    for path in sources:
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


def test_the_readme_layout_names_every_source_file():
    """A concern is found from the file names: the README's layout names each file."""
    readme = (REPO / "README.md").read_text()
    layout = readme[readme.index("## Layout") :]
    unnamed = [
        f"{top}/{p.name}"
        for top in ("sweep", "kernels")
        for p in sorted((REPO / top).glob("*.py"))
        if f"`{p.name}`" not in layout
    ]
    assert not unnamed, unnamed


def test_each_map_variable_names_its_source_encoding_and_flags():
    """Each MAP_VARIABLES entry says what fills it: a ChunkOutputs field and component
    (copied by compute.from_kernel, no glue by hand) or the sweep function that computes it,
    never both; every per-point kernel output is some variable's source; its flags name a
    table, and the final state's State fields are those of kernels.containers.State."""
    import importlib

    from kernels import ChunkOutputs
    from kernels.containers import State
    from sweep.attributes import FLAG_TABLES
    from sweep.variables import FROM_STATE, KERNEL_SOURCES, MAP_VARIABLES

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
    source = (REPO / "sweep" / "compute.py").read_text()
    assert not any(f'result["{name}"] =' in source for name in KERNEL_SOURCES)  # no glue
    writer = (REPO / "sweep" / "store.py").read_text()  # encoding and flags by entry, not name
    assert not re.search(r"\bname (==|!=|in|not in) [\"({A-Z]", writer)


# The functions over 80 lines, each on purpose (its comment says why): the eight-lane step's
# body, whose eight-lane values ride in registers from node to node; the pool's per-lane
# bookkeeping, which cost 10-50 % of the kernel's speed cut into functions; the single-run
# step loop, read beside the eight-lane one. And the kernel functions over 8 parameters: the
# split step and its part, the step's scalar pieces, which take the step's state one value
# at a time as single_run.advance holds it (a tuple of them would be built on every event).
LONG_FUNCTIONS = {"block._rest_of_step", "batch.run_pool", "single_run.advance"}
WIDE_FUNCTIONS = {"split.split_step", "split.monolithic_part"}


def _functions(top: str):
    for path in sorted((REPO / top).glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.FunctionDef):  # methods and nested functions too
                yield path, node


def test_files_functions_and_kernel_signatures_stay_within_the_house_sizes():
    """No source file over 400 lines, no function over 80 lines and no public kernel
    function over 8 parameters (the inline pieces of the step aside) but those named above."""
    long_files = [
        p.name
        for top in ("sweep", "kernels")
        for p in sorted((REPO / top).glob("*.py"))
        if len(p.read_text().splitlines()) > 400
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
