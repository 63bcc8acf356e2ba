"""The n-period stroboscopic map and Newton on it (numerics §9–13): the mathematics of
periodic orbits, without files or parameters' validation.

- ``period_map``: Φⁿ and its tangent, the multipliers and the bifurcation tests;
- ``newton``: Newton at a fixed parameter and with the pseudo-arclength condition;
- ``floquet``: a sweep point's multipliers on its true period."""

from sweep.faces import lazy

# name → the module of this wing that defines it, loaded when the name is first used
_FACE = {
    **dict.fromkeys(
        ("NEUTRAL_MARGIN", "true_period_orbit"),
        "floquet",
    ),
    **dict.fromkeys(
        (
            "REPEAT_TOL",
            "Arclength",
            "correct",
            "parameter_derivative",
            "Problem",
            "repeats",
            "Solution",
            "tangent",
        ),
        "newton",
    ),
    **dict.fromkeys(
        (
            "ORBIT_ALPHA",
            "excursion",
            "leading",
            "multipliers",
            "stiff_steps",
            "test_values",
            "turning_beyond",
        ),
        "period_map",
    ),
}
_MODULES = ()

__all__ = sorted([*_FACE, *_MODULES])
__getattr__, __dir__ = lazy(__name__, _FACE, _MODULES)
