"""A sweep's TOML file (``python -m sweep run grid.toml``): its [grid], [fixed], [numerics],
[limits] and [continuation] tables, read and checked for shape (the values are checked by
``sweep.spec.grid.make_spec`` as those of a call are)."""

from __future__ import annotations

from pathlib import Path


def load_sweep_file(path: str | Path) -> dict[str, dict]:
    """The tables of a sweep's TOML file: grid, fixed, numerics and limits (each a dict),
    and continuation (a dict, or None without a [continuation] table)."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python < 3.11
        import tomli as tomllib
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"grid file must be an existing TOML file, got {str(path)!r}")
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as err:
        raise ValueError(f"grid file {str(path)!r} cannot be read: {err}") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"grid file {str(path)!r} is not valid TOML: {err}") from None
    tables = ("grid", "fixed", "numerics", "limits", "continuation")
    unknown = set(data) - set(tables)
    if unknown:
        raise ValueError(
            f"grid file {str(path)!r}: unknown table(s) {sorted(unknown)}; "
            "allowed: [grid], [fixed], [numerics], [limits], [continuation]"
        )
    if "grid" not in data:
        raise ValueError(f"grid file {str(path)!r} has no [grid] table")
    for name in tables:
        if not isinstance(data.get(name, {}), dict):
            raise ValueError(
                f"grid file {str(path)!r}: {name} must be a table ([{name}] with name = value "
                f"lines), got {data[name]!r}"
            )
    out = {name: data.get(name, {}) for name in tables}
    out["continuation"] = data.get("continuation")  # absent: none
    return out


def load_toml(path: str | Path) -> tuple[dict, dict, dict]:
    """(grid, fixed, numerics) tables of a sweep's TOML file, for ``sweep.run(*…)``."""
    tables = load_sweep_file(path)
    return tables["grid"], tables["fixed"], tables["numerics"]
