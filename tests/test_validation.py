"""Every bad input is refused before a kernel runs, naming the parameter and the value."""

import math

import pytest

import sweep

BAD = [
    ("m", 0.0),
    ("m", -1.0),
    ("kappa", 0.0),
    ("kappa", -3.0),
    ("g1", -1e-9),
    ("g2", -0.1),
    ("d", -0.01),
    ("a2", 0.0),
    ("omega", 0.0),
    ("E", -0.2),
    ("alpha", 0.1),
    ("alpha", -0.5),
    ("dt", 0.0),
    ("dt", -1e-5),
    ("T", 0.0),
    ("output_dt", 0.0),
    ("m", math.nan),
    ("kappa", math.inf),
    ("omega", -math.inf),
    ("x0", math.nan),
    ("xdot0", math.inf),
    ("E", "0.2"),
    ("d", None),
    ("m", True),
]


@pytest.mark.parametrize("name,value", BAD)
def test_bad_real_parameter_names_itself(name, value):
    with pytest.raises(ValueError, match=rf"^{name} must be") as err:
        sweep.simulate(**{name: value})
    assert repr(value) in str(err.value) or str(value) in str(err.value)


@pytest.mark.parametrize("value", [4, 0, -25, 25.0, "25", True])
def test_bad_M(value):
    with pytest.raises(ValueError, match=r"^M must be an integer >= 5"):
        sweep.simulate(M=value)


@pytest.mark.parametrize(
    "T,dt,output_dt,samples,per_sample",
    [
        (1e-3, 2e-3, 2e-3, 1, 1),  # dt > T: one step of T
        (1.00000301, 1e-5, 1e-3, 1000, 101),  # T not a multiple of dt
        (2.0, 1e-5, 1.5e-5, 133333, 2),  # output_dt not a multiple of dt
        (0.0105, 1e-4, 1e-3, 10, 11),  # T not a multiple of output_dt
    ],
)
def test_any_positive_T_and_output_dt(T, dt, output_dt, samples, per_sample):
    """The step is the largest <= dt that gives whole steps between evenly spread samples up
    to T, and the Dataset says which (as a sweep point's time step)."""
    ds = sweep.simulate(T=T, dt=dt, output_dt=output_dt, E=0.0)
    step = ds.attrs["time_step"]
    assert ds.sizes["time"] == samples + 1 and ds.attrs["steps"] == samples * per_sample
    assert step <= dt and step == pytest.approx(T / (samples * per_sample), rel=1e-12)
    assert ds.time.values[-1] == pytest.approx(T, rel=1e-12) and ds.attrs["dt"] == dt
    assert ds.attrs["output_dt"] == pytest.approx(T / samples, rel=1e-12)


def test_whole_multiples_keep_dt_itself():
    ds = sweep.simulate(T=0.01, dt=1e-4, output_dt=1e-3)
    assert ds.attrs["time_step"] == 1e-4 and ds.attrs["steps"] == 100


@pytest.mark.parametrize("x0", [0.2, -0.15])
def test_initial_tip_outside_the_stops(x0):
    with pytest.raises(ValueError, match=r"^x0 = .* outside the stops"):
        sweep.simulate(x0=x0, g1=0.1, g2=0.1)


def test_initial_tip_inside_asymmetric_stops_is_fine():
    ds = sweep.simulate(x0=0.05, g1=0.06, g2=0.01, T=1e-3, dt=1e-4, output_dt=1e-4)
    assert ds.attrs["x0"] == 0.05


@pytest.mark.parametrize(
    "name,value", [("scheme", "implicit"), ("forcing", "exact"), ("scheme", None)]
)
def test_unknown_names(name, value):
    with pytest.raises(ValueError, match=rf"^{name} must be one of"):
        sweep.simulate(**{name: value})
