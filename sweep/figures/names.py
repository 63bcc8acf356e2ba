"""The maps a sweep's file can be drawn as, by name (``maps.PLOTS`` draws each): read by the
command line's help without importing matplotlib."""

MAP_NAMES = (
    "resonance",
    "spectral",
    "orbit",
    "period",
    "noise",
    "lyapunov",
    "regime",
    "floquet",
    "impacts",
    "status",
    "response",
    "basin",
)
