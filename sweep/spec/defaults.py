"""The main job's sweep: what ``python -m sweep run`` computes without a grid file (the
README's quick start), and what the benchmarks and the gallery time and draw."""

# The main job: a few hundred points over the paper's ranges, under two minutes on 2 cores.
DEFAULT_GRID = {
    "omega": {"start": 5.0, "stop": 120.0, "num": 47},
    "m": [0.1, 1.0, 10.0],
    "kappa": [1e4, 1e5],
    "d": [0.001, 0.01],
}


DEFAULT_FIXED = {"E": 0.2}


DEFAULT_NUMERICS = {"dt": 1e-4, "transient_periods": 20, "record_periods": 40}


# Two whole ω-lines per task: six tasks of equal cost (three per worker on two cores), each
# with enough short points beside its two longest (ω = 5) to keep the kernel's lanes busy
DEFAULT_CHUNK_SIZE = 2 * 47
