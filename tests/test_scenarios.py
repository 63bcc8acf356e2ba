"""Each of the paper's scenario scripts (Figures 2–8) runs with a short --T."""

import importlib.util
from pathlib import Path

import pytest
import xarray as xr

SCRIPTS = sorted((Path(__file__).parents[1] / "scripts").glob("figure*.py"))


def load(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_all_seven_figures_have_a_script():
    assert [p.stem.split("_")[0] for p in SCRIPTS] == [f"figure{i}" for i in range(2, 9)]


@pytest.mark.parametrize("path", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_scenario_runs(path, tmp_path):
    module = load(path)
    assert module.__doc__ and "Parameters" in module.__doc__
    module.main(["--T", "0.05", "--out", str(tmp_path)])
    assert (tmp_path / f"{path.stem}.png").stat().st_size > 10_000
    with xr.open_dataset(tmp_path / f"{path.stem}.nc") as ds:
        assert ds.attrs["T"] == 0.05
        for name in ("omega", "E", "m", "kappa", "d", "xdot0"):
            assert ds.attrs[name] == module.PARAMETERS.get(name, ds.attrs[name])


def test_example_sweep_is_a_valid_spec():
    from sweep.spec.grid import make_spec

    module = load(Path(__file__).parents[1] / "scripts" / "example_sweep.py")
    spec = make_spec(module.GRID, module.FIXED, module.NUMERICS)
    assert spec.shape == (116, 4, 5, 3) and spec.n_points == 6960
    assert spec.numerics.max_contact_resolution == 0.5


def test_hysteresis_script_draws_both_directions(tmp_path, capsys):
    module = load(Path(__file__).parents[1] / "scripts" / "hysteresis_continuation.py")
    module.main(["--out", str(tmp_path / "h.nc")])
    table = capsys.readouterr().out.splitlines()
    assert table[0].split() == ["omega", "up", "down", "|up-down|/max"]
    omega, up, down = table[11].split()[:3]
    assert omega == "80"  # the two branches of tests/test_continuation.py
    assert float(up) == pytest.approx(0.163281, rel=1e-4)
    assert float(down) == pytest.approx(0.053094, rel=1e-4)
    assert (tmp_path / "h_response.png").stat().st_size > 10_000
