"""The single-run API against the checked numbers of numerics §6 and independent references."""

import math
import warnings

import numpy as np
import pytest

from kernels import status
from sweep import SimulationError
from tests.conftest import harmonic, log_slope, transmissibility
from tests.reference import rk4_tip

NO_CONTACT = dict(g1=10.0, g2=10.0)


def gain(simulate, omega, forcing="consistent", periods=24, window=12, dt=1e-4):
    """|tip| / |support| at the drive frequency over the last ``window`` whole periods."""
    steps_per_period = round(2 * math.pi / omega / dt)
    dt = 2 * math.pi / omega / steps_per_period  # whole periods on the time grid
    ds = simulate(
        omega=omega,
        E=0.01,
        **NO_CONTACT,
        T=periods * steps_per_period * dt,
        dt=dt,
        output_dt=dt,
        forcing=forcing,
        energy=False,
    )
    n = window * steps_per_period
    t = ds.time.values[-n:]
    return abs(harmonic(t, ds.tip.values[-n:], omega)) / abs(
        harmonic(t, ds.support.values[-n:], omega)
    )


def test_dataset_layout(warm_simulate):
    ds = warm_simulate(T=0.1, dt=1e-4, output_dt=1e-3, snapshots=True, energy=True)
    np.testing.assert_allclose(ds.time.values, np.arange(101) * 1e-3, atol=1e-15)
    for name in (
        "tip",
        "slider",
        "contact_force",
        "support",
        "kinetic_energy",
        "elastic_energy",
        "contact_energy",
        "slider_energy",
        "support_work",
        "viscous_dissipation",
        "beam",
        "n_impacts",
        "contact_fraction",
        "max_penetration",
    ):
        assert name in ds, name
    for name, var in ds.variables.items():
        assert var.attrs.get("units") and var.attrs.get("long_name"), name
    for name in ("omega", "E", "m", "kappa", "d", "g1", "g2", "a2", "M", "dt", "alpha", "scheme"):
        assert name in ds.attrs
    # true coordinates: the last beam node is the clamp, moving with the support
    np.testing.assert_array_equal(ds.beam.values[:, -1], ds.support.values)
    np.testing.assert_array_equal(ds.beam.values[:, 0], ds.tip.values)


def test_free_vibration_gives_omega1(warm_simulate):
    # the start-up excites the free first mode; no contact, no damping
    ds = warm_simulate(
        omega=10.0, E=0.01, **NO_CONTACT, T=20.0, dt=1e-4, output_dt=1e-3, energy=False
    )
    y = ds.tip.values - ds.tip.values.mean()
    nfft = 2**20
    spec = np.abs(np.fft.rfft(y * np.hanning(y.size), nfft))
    freq = 2 * math.pi * np.fft.rfftfreq(nfft, 1e-3)
    i = np.argmax(np.where((freq > 40) & (freq < 100), spec, 0.0))
    a, b, c = np.log(spec[i - 1 : i + 2])
    peak = freq[i] + 0.5 * (a - c) / (a - 2 * b + c) * (freq[1] - freq[0])
    assert peak == pytest.approx(60.817, abs=0.01)


def test_transmissibility_and_static_gain(warm_simulate):
    assert gain(warm_simulate, 10.0) == pytest.approx(transmissibility(10.0), rel=5e-4)
    assert transmissibility(10.0) == pytest.approx(1.0428, abs=1e-4)
    assert gain(warm_simulate, 1.0, periods=6, window=4) == pytest.approx(1.0, rel=5e-3)
    # the paper's transformed variable carries an O(h²) error: static gain 0.976 (numerics §3)
    assert gain(warm_simulate, 1.0, "paper", periods=6, window=4) == pytest.approx(0.976, abs=2e-3)


VISCOUS_CONTACT = dict(omega=10.0, E=0.2, m=1.0, kappa=1e5, g1=0.1, g2=0.1, M=25, T=1.0)


def test_second_order_in_dt(warm_simulate):
    kw = dict(VISCOUS_CONTACT, d=0.005, output_dt=2e-3, energy=False)
    ref = warm_simulate(dt=2.5e-6, **kw)
    assert int(ref.n_impacts) >= 4
    dts = np.array([4e-4, 2e-4, 1e-4, 5e-5])
    scale = abs(ref.tip.values).max()
    errors = [
        abs(warm_simulate(dt=dt, **kw).tip.values - ref.tip.values).max() / scale for dt in dts
    ]
    assert log_slope(dts, errors) == pytest.approx(2.0, abs=0.15)
    assert errors[2] < 3e-4  # numerics §5: ~1e-4 at dt = 1e-4


def test_agrees_with_independent_rk4(warm_simulate):
    kw = dict(VISCOUS_CONTACT, d=0.001, output_dt=1e-3)
    ref = rk4_tip(dt=1e-6, **kw)
    scale = abs(ref).max()
    fine = warm_simulate(dt=1e-5, **kw, energy=False)
    assert int(fine.n_impacts) >= 4
    assert abs(fine.tip.values - ref).max() / scale < 1e-5
    coarse = warm_simulate(dt=1e-4, **kw, energy=False)
    assert abs(coarse.tip.values - ref).max() / scale < 1e-3


def test_energy_conserved_over_many_impacts(warm_simulate):
    # α = 0 (trapezoidal), no damping, no drive: a light slider launched at the tip
    m = 0.01
    ds = warm_simulate(
        alpha=0.0, d=0.0, E=0.0, m=m, kappa=1e4, xdot0=-1.0, T=5.0, dt=1e-5, energy=True
    )
    assert int(ds.n_impacts) >= 10
    total = ds.total_energy.values
    assert abs(total - m / 2).max() < 1e-3 * (m / 2)
    assert ds.kinetic_energy.values.max() > 0.1 * m / 2  # energy did go into the beam


@pytest.mark.parametrize("forcing", ["consistent", "paper"])
def test_energy_balance_closes_with_viscosity_and_drive(warm_simulate, forcing):
    kw = dict(omega=10.0, E=0.2, m=1.0, kappa=1e4, d=0.01, T=2.0, dt=1e-5, forcing=forcing)
    ds = warm_simulate(alpha=0.0, **kw, energy=True)
    work = float(ds.support_work[-1])
    assert float(ds.viscous_dissipation[-1]) > 0.3 * work  # viscosity matters here
    assert abs(ds.energy_balance_error.values).max() < 1e-6 * work
    # HHT α < 0: the midpoint work integrals are the trapezoidal rule's own balance, so a
    # small mismatch is booked while the impulsive start-up rings in the stiffest modes;
    # after that the balance holds step by step
    ds = warm_simulate(alpha=-0.01, **kw, energy=True)
    residual = ds.energy_balance_error.values
    assert abs(residual).max() < 2e-3 * work
    after_start = residual[ds.time.values >= 0.01]
    assert abs(after_start - after_start[0]).max() < 1e-5 * work


def test_rigid_limit_monolithic_and_staggered(warm_simulate):
    with pytest.warns(RuntimeWarning, match="under-resolved"):
        ds = warm_simulate(kappa=1e12, m=0.01, dt=1e-4, T=2.0)
    assert int(ds.n_impacts) > 0
    assert np.isfinite(ds.tip.values).all() and np.isfinite(ds.slider.values).all()
    assert float(ds.max_penetration) < 1e-4
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        with pytest.raises(SimulationError, match="staggered") as err:
            warm_simulate(kappa=1e12, m=0.01, dt=1e-4, T=2.0, scheme="staggered")
    assert err.value.status == status.STAGGERED_UNSTABLE


def test_staggered_agrees_when_stable(warm_simulate):
    kw = dict(m=10.0, kappa=1e4, d=0.005, T=1.0, dt=1e-5, energy=False)
    mono = warm_simulate(**kw).tip.values
    stag = warm_simulate(scheme="staggered", **kw).tip.values
    assert abs(mono - stag).max() < 1e-4 * abs(mono).max()
    assert abs(mono - stag).max() > 0  # it is a different scheme


def symmetric_run(simulate, g1, g2):
    omega = 10.0
    per_period = 6000
    dt = 2 * math.pi / omega / per_period
    ds = simulate(
        omega=omega,
        E=0.2,
        m=1e3,
        kappa=1e5,
        d=0.002,
        g1=g1,
        g2=g2,
        T=30 * per_period * dt,
        dt=dt,
        output_dt=10 * dt,
        energy=False,
    )
    n = 10 * per_period // 10
    t, tip = ds.time.values[-n:], ds.tip.values[-n:]
    amps = np.array([abs(harmonic(t, tip, k * omega)) for k in range(1, 7)])
    return amps / amps[0]


def test_symmetric_stops_give_odd_harmonics_only(warm_simulate):
    rel = symmetric_run(warm_simulate, 0.1, 0.1)
    assert rel[2] > 0.1 and rel[4] > 0.03  # 3ω and 5ω are excited
    assert max(rel[1], rel[3], rel[5]) < 0.01  # 2ω, 4ω, 6ω are not
    # asymmetric stops break the half-wave symmetry: even harmonics appear
    rel = symmetric_run(warm_simulate, 0.05, 0.15)
    assert rel[1] > 0.03


def test_asymmetric_gaps_set_the_contact_thresholds(warm_simulate):
    g1, g2 = 0.04, 0.15
    ds = warm_simulate(g1=g1, g2=g2, m=5.0, kappa=1e5, T=2.0, dt=1e-5, output_dt=1e-5, energy=False)
    s = ds.tip.values - ds.slider.values
    fc = ds.contact_force.values
    kappa = ds.attrs["kappa"]
    assert (fc > 0).any() and (fc < 0).any()
    # fc = κ(s − g) exactly in the solve; s read back as u₀ − x carries a few ulps of the
    # gap (the tiny penetrations just after an onset located inside a step show them)
    ulps = kappa * 4 * np.spacing(g2)
    np.testing.assert_allclose(fc[fc > 0], kappa * (s[fc > 0] - g2), rtol=1e-8, atol=ulps)
    np.testing.assert_allclose(fc[fc < 0], kappa * (s[fc < 0] + g1), rtol=1e-8, atol=ulps)
    free = fc == 0
    assert ((s[free] <= g2 + 1e-12) & (s[free] >= -g1 - 1e-12)).all()


def test_drive_phase_recurrence_matches_direct_evaluation(warm_simulate):
    ds = warm_simulate(
        omega=37.0, E=0.3, T=20.0, dt=2e-5, output_dt=2e-5, energy=False, kappa=1e6, m=1e3
    )
    t = ds.time.values
    assert abs(ds.support.values - 0.3 * np.sin(37.0 * t)).max() < 1e-12


def test_non_finite_state_raises(warm_simulate):
    with pytest.raises(SimulationError, match="non_finite") as err:
        warm_simulate(E=1e300, T=2.0, dt=1e-4, energy=False)
    assert err.value.status == status.NONFINITE


def test_deep_penetration_is_flagged(warm_simulate):
    with pytest.warns(RuntimeWarning, match="deeper into a stop"):
        ds = warm_simulate(m=1e3, kappa=1.0, T=1.0, dt=1e-4)
    assert ds.attrs["status"] == status.DEEP_PENETRATION
    assert float(ds.max_penetration) > 0.1
