"""What a file says of how it was made: the package's version with its git
revision, the initial state a run took and where it came from, how the Lyapunov exponents'
tangent vectors were normed, started and renormalised, the call as it was made, and the
``peak`` dimension counted from 1 as ``exponent`` is."""

import json
import math
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import sweep
from kernels.step.tangent import new_tangents
from sweep.store.files import write_netcdf
from sweep.store.lineage import git_revision, package_version
from sweep.variables.attributes import LYAPUNOV_METHOD, LYAPUNOV_SCHEDULE

ROOT = Path(sweep.__file__).resolve().parent.parent  # the package's checkout, if it is one
QUICK = dict(T=0.01, dt=1e-4, output_dt=1e-3)
NUMERICS = {"transient_periods": 1, "record_periods": 2, "samples_per_period": 8, "max_order": 2}


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    """A sweep of two points (one exponent by default), read back from its file."""
    store = tmp_path_factory.mktemp("maps") / "maps.nc"
    sweep.run({"omega": [40.0, 50.0]}, {"E": 0.02}, NUMERICS, store=store, progress=False).close()
    with xr.open_dataset(store) as ds:
        yield ds.load()


# --- the package's version and its git revision ----------------------------------------------


def git(root: Path, *args: str) -> str:
    who = ["-c", "user.name=test", "-c", "user.email=test@example.org"]
    done = subprocess.run(
        ["git", "-C", str(root), *who, *args], capture_output=True, text=True, check=True
    )
    return done.stdout.strip()


@pytest.fixture
def checkout(tmp_path):
    """A git checkout with one commit, laid out as this package's (pyproject.toml on top)."""
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    root = tmp_path / "checkout"
    root.mkdir()
    (root / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    git(root, "init", "-q")
    git(root, "add", "pyproject.toml")
    git(root, "commit", "-q", "-m", "first")
    return root


def test_git_revision_names_the_commit_and_a_dirty_tree(checkout):
    commit = git(checkout, "rev-parse", "--short", "HEAD")
    assert git_revision(checkout) == f"g{commit}"
    git(checkout, "tag", "v0.1.0")  # a tag does not replace the hash
    assert git_revision(checkout) == f"g{commit}"
    (checkout / "notes.txt").write_text("untracked")  # untracked files leave it clean
    assert git_revision(checkout) == f"g{commit}"
    (checkout / "pyproject.toml").write_text("[project]\nname = 'y'\n")
    assert git_revision(checkout) == f"g{commit}.dirty"
    assert not (checkout / ".git" / "index.lock").exists()


def test_git_revision_falls_back_without_a_checkout_or_a_git(checkout, tmp_path, monkeypatch):
    assert git_revision(checkout / "no_such_folder") is None
    plain = tmp_path / "plain"  # an installed copy: no .git beside it
    plain.mkdir()
    (plain / "pyproject.toml").write_text("")
    assert git_revision(plain) is None
    inside = checkout / "site-packages"  # a folder inside another project's repository
    inside.mkdir()
    assert git_revision(inside) is None
    sleep = shutil.which("sleep")
    bin_folder = tmp_path / "bin"
    bin_folder.mkdir()
    monkeypatch.setenv("PATH", str(bin_folder))  # no git at all
    assert git_revision(checkout) is None
    slow = bin_folder / "git"  # a git that hangs, with a child holding its output open
    slow.write_text(f"#!/bin/sh\n{sleep} 60\necho 1234567\n")
    slow.chmod(0o755)
    start = time.perf_counter()
    assert git_revision(checkout, timeout=0.5) is None
    assert time.perf_counter() - start < 10.0  # the timeout, not the 60 s sleep
    slow.write_text("#!/bin/sh\necho 'fatal: not a git repository' >&2\nexit 128\n")
    assert git_revision(checkout) is None


def test_every_file_records_the_version_with_its_revision(maps, tmp_path):
    version = package_version()
    revision = git_revision(ROOT)
    assert version == (sweep.__version__ if revision is None else f"{sweep.__version__}+{revision}")
    if (ROOT / ".git").exists() and shutil.which("git"):
        assert re.fullmatch(r"\d+\.\d+\.\d+\+g[0-9a-f]{7,40}(\.dirty)?", version), version
    run = tmp_path / "run.nc"
    write_netcdf(sweep.simulate(**QUICK), run)
    with xr.open_dataset(run) as ds:
        attrs = dict(ds.attrs)
    for found in (attrs, maps.attrs):
        assert found["source"] == f"beam-slider-sweep {version}"
        assert found["package_version"] == version
    # a point's run names its sweep file in source; its version stays
    again = sweep.point(maps.encoding["source"], omega=50.0)
    assert again.attrs["package_version"] == version


# --- the initial state a run took ----------------------------------------------------------------


def test_a_run_from_a_file_records_the_state_it_took_and_where_from(tmp_path, warm_simulate):
    """The issue: a run from a previous run's file recorded '<Dataset>' and x0 = 0 while its
    slider started at 0.0117."""
    path = tmp_path / "first.nc"
    write_netcdf(warm_simulate(**QUICK, x0=0.0117, xdot0=0.1), path)
    with xr.open_dataset(path) as first:
        first = first.load()
    rest = warm_simulate(**QUICK, initial_state=first)
    assert rest.attrs["start"] == "continued"
    t = float(first.final_time)
    assert rest.attrs["initial_state"] == (
        f"the file {str(path)!r}: the final state of a run, at t = {t!r}"
    )
    expected = {  # the start it took, not the parameters' x0 = xdot0 = u0 = v0 = 0
        "x0": float(first.final_x),
        "xdot0": float(first.final_xdot),
        "u0": float(first.final_u[0]),
        "v0": float(first.final_v[0]),
    }
    assert {name: rest.attrs[name] for name in expected} == expected
    assert expected["x0"] == pytest.approx(0.0117 + 0.1 * 0.01, abs=1e-5)
    assert expected["u0"] != 0.0 and expected["v0"] != 0.0
    assert rest.slider.values[0] == expected["x0"]  # its first sample is that state
    assert rest.time.values[0] == t
    assert "'<Dataset>'" not in rest.attrs["history"]
    assert (
        f"initial_state=<Dataset: the file {str(path)!r}: the final state of a run"
        in (rest.attrs["history"])
    )
    assert "x0=0.0, xdot0=0.0," in rest.attrs["history"]  # the call, as it was made
    # a run from its parameters records them
    plain = warm_simulate(**QUICK, x0=0.0117, xdot0=0.5)
    assert (plain.attrs["x0"], plain.attrs["xdot0"]) == (0.0117, 0.5)
    assert "initial_state" not in plain.attrs


def test_a_run_from_a_sweep_point_names_the_point(maps, warm_simulate):
    state = maps.sel(omega=50.0, m=1.0, kappa=1e4, d=0.0)
    run = warm_simulate(**QUICK, omega=50.0, initial_state=state)
    assert run.attrs["start"] == "restarted at drive phase 0"
    assert run.attrs["initial_state"] == (
        f"the file {maps.encoding['source']!r}: the final state of a sweep point at omega = 50.0, "
        f"m = 1.0, kappa = 10000.0, d = 0.0 (sweep spec {maps.attrs['spec_hash']})"
    )
    assert run.attrs["x0"] == float(state.final_x) != 0.0
    assert run.attrs["u0"] == float(state.final_u[0])
    in_memory = warm_simulate(**QUICK, omega=50.0, initial_state=state.drop_encoding())
    assert in_memory.attrs["initial_state"].startswith("a Dataset in memory: the final state")


# --- the Lyapunov exponents' method ----------------------------------------------------------


def start_vectors(text: str, k: int, M: int) -> tuple[np.ndarray, np.ndarray]:
    """The start vectors as ``lyapunov_start`` writes them, before their orthonormalisation."""
    beam_formula, slider_formula = re.findall(r"= (sin|cos)\(([^)]*)\)", text)
    i = np.arange(M)[None, None, :]
    c = np.arange(3)[None, :, None]
    j = np.arange(k)[:, None, None]
    beam = getattr(np, beam_formula[0])(eval(beam_formula[1], {"i": i, "c": c, "j": j}))
    c = np.arange(4)[None, :]
    j = np.arange(k)[:, None]
    slider = getattr(np, slider_formula[0])(eval(slider_formula[1], {"c": c, "j": j}))
    return beam, slider


def norm_weights(text: str, a2: float, M: int) -> tuple[np.ndarray, np.ndarray]:
    """Squared weights of (du, dv, da) and of (dx, dxdot, dxddot, dfc) in ``lyapunov_norm``."""
    factor = float(re.search(r"omega_ref = ([0-9.]+)\*sqrt\(a2\)", text).group(1))
    w = 1.0 / (factor * math.sqrt(a2)) ** 2
    return np.array([1.0, w, 0.0])[:, None] * np.ones(M), np.array([1.0, w, 0.0, 0.0])


def test_lyapunov_variables_record_their_norm_renormalisation_and_start(maps, warm_simulate):
    k, M, a2, omega, dt = 3, 25, 300.0, 30.0, 1e-4
    drive = dict(omega=omega, E=0.02, dt=dt, output_dt=1e-2, lyapunov_count=k)
    run = warm_simulate(**drive, T=1.0)
    attrs = run.lyapunov.attrs
    assert run.lyapunov_running.attrs["lyapunov_start"] == attrs["lyapunov_start"]
    steps = round(2 * math.pi / omega / dt)
    assert attrs["lyapunov_renormalisation_steps"] == steps == 2094
    assert attrs["lyapunov_renormalisation_interval"] == steps * run.attrs["time_step"]
    np.testing.assert_allclose(
        np.diff(run.lyapunov_time.values), attrs["lyapunov_renormalisation_interval"], rtol=1e-12
    )
    assert attrs["lyapunov_start_time"] == 0.0
    assert attrs["lyapunov_reference_frequency"] == 3.5160152 * math.sqrt(a2)
    # the start the attribute describes is the kernel's: its formula, orthonormalised in
    # the norm the other attribute describes, gives the kernel's start vectors
    start = new_tangents(k, M, steps, 0, a2)
    beam, slider = start_vectors(attrs["lyapunov_start"], k, M)
    beam_w, slider_w = norm_weights(attrs["lyapunov_norm"], a2, M)
    assert 1.0 / attrs["lyapunov_reference_frequency"] == start.v_scale
    for j in range(k):  # modified Gram-Schmidt, in order, as the attribute says
        for i in range(j):
            dot = np.sum(beam_w * beam[i] * beam[j]) + np.sum(slider_w * slider[i] * slider[j])
            beam[j] -= dot * beam[i]
            slider[j] -= dot * slider[i]
        norm = math.sqrt(np.sum(beam_w * beam[j] ** 2) + np.sum(slider_w * slider[j] ** 2))
        beam[j] /= norm
        slider[j] /= norm
    np.testing.assert_allclose(start.beam, beam, rtol=0, atol=1e-12)
    np.testing.assert_allclose(start.slider, slider, rtol=0, atol=1e-12)
    # a continued run counts from where it goes on
    more = warm_simulate(**drive, T=0.5, initial_state=run)
    assert more.lyapunov.attrs["lyapunov_start_time"] == float(run.final_time)
    # a sweep's exponents: the same norm and start, renormalised each period of the window
    sweep_attrs = {**LYAPUNOV_METHOD, **LYAPUNOV_SCHEDULE["sweep"]}
    for name in ("lyapunov", "lyapunov_error"):
        assert {key: maps[name].attrs[key] for key in sweep_attrs} == sweep_attrs, name
    assert "once a drive period" in maps.lyapunov.attrs["lyapunov_renormalisation"]


# --- history as called; peak counted from 1 -------------------------------------------------


def test_history_records_the_call_as_it_was_made(warm_simulate):
    run = warm_simulate(omega=61, **QUICK, limits={"max_memory": 1e9}, lyapunov_count=1)
    history = run.attrs["history"]
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ: sweep\.simulate\(.*\)", history)
    call = history.split(": ", 1)[1]
    assert call.startswith("sweep.simulate(omega=61, E=0.2, m=1.0,")  # 61 as passed, not 61.0
    assert "T=0.01, dt=0.0001," in call and "output_dt=0.001," in call
    assert "limits={'max_memory': 1000000000.0}" in call  # the limits it was run under
    assert call.endswith("lyapunov_count=1)")


def test_peak_counts_from_one_as_exponent_does(maps):
    assert maps.exponent.values.tolist() == [1]
    assert maps.peak.values.tolist() == list(range(1, maps.sizes["peak"] + 1))
    assert "1 = the strongest" in maps.peak.attrs["long_name"]
    # peaks count from 1 since format 5; format 6 added the map stick_fraction; 7 takes the
    # Floquet multipliers on the orbit's smooth map, 8 from DΦⁿ at the fixed point itself,
    # 9 DΦⁿ from runs of whole steps (the same to rounding), 10 refined runs from the final
    # state
    assert json.loads(maps.attrs["spec"])["format"] == 10
