"""Collects the figures the benchmarks measure and prints them side by side, with ratios."""

RESULTS: dict[str, tuple[float, str]] = {}


def record(benchmark, name: str, work: float, unit: str) -> float | None:
    """Store work / best time (e.g. steps per second) under ``name``; None when disabled."""
    if benchmark.disabled or benchmark.stats is None:
        return None
    rate = work / benchmark.stats.stats.min
    benchmark.extra_info[unit] = rate
    RESULTS[name] = (rate, unit)
    return rate


def pytest_terminal_summary(terminalreporter):
    if not RESULTS:
        return
    tr = terminalreporter
    tr.section("throughput (best of the rounds)")
    for name, (rate, unit) in RESULTS.items():
        tr.write_line(f"{name:<58} {rate:12.4g} {unit}")
    pairs = [
        ("batched kernel, default grid", "single-run kernel, default grid"),
        ("single-run kernel, one run (", "NumPy + solve_banded HHT loop"),
        ("sweep.simulate, whole call, defaults", "NumPy + solve_banded HHT loop"),
        ("kernel at equal accuracy", "solve_ivp Radau (analytic Jacobian)"),
        ("default sweep, 2 workers", "default sweep, 1 worker (points"),
        ("default sweep, 1 worker (point-steps", "batched kernel, default grid"),
        # the cost of one Lyapunov exponent: (time with) / (time without) per point-step
        ("batched kernel, default grid", "batched kernel + 1 Lyapunov exponent"),
        ("continuation sweep, 2 workers", "continuation sweep, 1 worker"),
        # the rail's terms on: over the same grid's points without them
        ("rail on, batched kernel, k = 0", "batched kernel, default grid"),
        ("rail on, batched kernel, k = 1", "batched kernel + 1 Lyapunov exponent"),
    ]
    for a, b in pairs:
        hits_a = [k for k in RESULTS if k.startswith(a)]
        hits_b = [k for k in RESULTS if k.startswith(b)]
        if hits_a and hits_b:
            ratio = RESULTS[hits_a[0]][0] / RESULTS[hits_b[0]][0]
            tr.write_line(f"ratio  {hits_a[0]} / {hits_b[0]}: {ratio:.3g}")
