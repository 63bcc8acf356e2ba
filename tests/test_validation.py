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


def test_dt_larger_than_T():
    with pytest.raises(ValueError, match=r"^dt must be <= T"):
        sweep.simulate(T=1e-3, dt=2e-3, output_dt=2e-3)


def test_T_not_a_multiple_of_dt():
    with pytest.raises(ValueError, match=r"^T must be a positive multiple of dt"):
        sweep.simulate(T=1.00000301, dt=1e-5)


def test_output_dt_not_a_multiple_of_dt():
    with pytest.raises(ValueError, match=r"^output_dt must be a positive multiple of dt"):
        sweep.simulate(dt=1e-5, output_dt=1.5e-5)


def test_T_not_a_multiple_of_output_dt():
    with pytest.raises(ValueError, match=r"^T must be a multiple of output_dt"):
        sweep.simulate(T=0.0105, dt=1e-4, output_dt=1e-3)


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
