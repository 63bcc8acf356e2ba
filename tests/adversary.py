"""What the adversarial test files share: a tiny grid, a sweep of it, a file's identity (every
value and attribute but the time it ran). Their fixtures ``client`` and ``reference`` are in
``tests/conftest.py``."""

import xarray as xr

import sweep
from sweep.cli.commands import main
from sweep.store.lineage import RUN_ATTRIBUTES

GRID = {"omega": [40.0, 60.0, 80.0], "m": [1.0]}
NUMERICS = {"transient_periods": 2, "record_periods": 2, "samples_per_period": 16, "max_order": 4}
# GRID and NUMERICS as a TOML file, for the command line
TOML = """[grid]
omega = [40.0, 60.0, 80.0]
m = [1.0]
[numerics]
transient_periods = 2
record_periods = 2
samples_per_period = 16
max_order = 4
"""


def clean(ds: xr.Dataset) -> xr.Dataset:
    ds = ds.load()
    for name in RUN_ATTRIBUTES:  # the time it ran: all else is the file's identity
        ds.attrs.pop(name)
    return ds


def run(store, client, fixed=None, **kw):
    kw.setdefault("chunk_size", 1)
    return sweep.run(GRID, fixed, NUMERICS, store=store, scheduler=client, **kw)


def exits(argv, capsys) -> tuple[int, str]:
    """The command line's exit code and what it wrote to stderr."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as stop:
        code = stop.code
    return code, capsys.readouterr().err
