"""Resumable storage of a sweep (GUIDE practice 6).

While a sweep runs, each finished chunk is written as ``<store>.parts/chunk-NNNNNN.npz``
by one writer (the process that schedules), through a temporary file and an atomic rename,
so a chunk file is either whole or absent. ``<store>.parts/manifest.json`` holds the spec,
its hash and the chunking: a rerun with the same spec skips the chunks present; a rerun
with another spec is refused. The chunks also go, one at a time and as they arrive, into
the single CF netCDF4 file (``MapsWriter``, on a temporary name renamed once it is complete);
the parts are removed after that.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import netCDF4
import numpy as np

from kernels import status
from sweep.grid import SweepSpec
from sweep.io import atomic_write
from sweep.variables import GRID_DIMS, MAP_COORDINATES, MAP_VARIABLES, RESONANCE_VARIABLES

MANIFEST = "manifest.json"


class ChunkStore:
    """The parts folder of one sweep store."""

    def __init__(self, store: Path, spec: SweepSpec, chunk_size: int):
        self.store = store
        self.parts = store.with_name(store.name + ".parts")
        self.spec = spec
        self.chunk_size = chunk_size

    @property
    def n_chunks(self) -> int:
        return -(-self.spec.n_points // self.chunk_size)

    def chunk_range(self, i: int) -> tuple[int, int]:
        start = i * self.chunk_size
        return start, min(start + self.chunk_size, self.spec.n_points)

    def chunk_path(self, i: int) -> Path:
        return self.parts / f"chunk-{i:06d}.npz"

    @classmethod
    def open(cls, store: Path, spec: SweepSpec, chunk_size: int, history: str) -> ChunkStore:
        """Create the parts folder, or reopen one made from the same spec (resume)."""
        parts = store.with_name(store.name + ".parts")
        manifest_path = parts / MANIFEST
        if manifest_path.exists():
            manifest = json.loads(manifest_path.read_text())
            if manifest["spec_hash"] != spec.hash or manifest["spec"] != spec.canonical():
                raise ValueError(
                    f"store {str(store)!r} holds an unfinished sweep of a different spec "
                    f"(hash {manifest['spec_hash']}, this spec {spec.hash}); refusing to mix "
                    f"results: remove {str(parts)!r} or choose another store"
                )
            self = cls(store, spec, int(manifest["chunk_size"]))
            self.history = manifest["history"]
            return self
        parts.mkdir(exist_ok=True)
        manifest = {
            "spec": spec.canonical(),
            "spec_hash": spec.hash,
            "chunk_size": chunk_size,
            "n_points": spec.n_points,
            "history": history,
        }
        atomic_write(manifest_path, lambda tmp: Path(tmp).write_text(json.dumps(manifest)))
        self = cls(store, spec, chunk_size)
        self.history = history
        return self

    def done(self) -> set[int]:
        return {int(p.stem.split("-")[1]) for p in self.parts.glob("chunk-*.npz")}

    def write_chunk(self, i: int, result: dict) -> None:
        def write(tmp):
            with open(tmp, "wb") as fh:
                np.savez(fh, **result)

        atomic_write(self.chunk_path(i), write)

    def read_chunk(self, i: int) -> dict:
        with np.load(self.chunk_path(i)) as data:
            return {k: data[k] for k in data.files}

    def remove(self) -> None:
        shutil.rmtree(self.parts, ignore_errors=True)


def failed_chunk(spec: SweepSpec, start: int, stop: int) -> dict:
    """Results for points whose task raised: NaN numbers, status TASK_FAILED."""
    n = stop - start
    out = {}
    for name, (extra, dtype, _, _) in MAP_VARIABLES.items():
        shape = (n, *(_extra_size(spec, e) for e in extra))
        out[name] = np.full(shape, np.nan) if dtype == "f8" else np.full(shape, -1, dtype=dtype)
    out["status"] = np.full(n, status.TASK_FAILED, dtype=np.int8)
    return out


def _extra_size(spec: SweepSpec, dim: str) -> int:
    nm = spec.numerics
    if dim == "order":
        return nm["max_order"] * nm["record_periods"] + 1
    if dim == "strobe":
        return nm["strobe_count"]
    raise KeyError(dim)


def omega_slabs(spec: SweepSpec, start: int, stop: int):
    """Split flat points start … stop−1 (ω fastest, then d, κ, m) into boxes of the file.

    Each box is a run along ω at one (m, κ, d), or whole ω-lines at one (m, κ) and
    consecutive d, which one write covers. Yields (omega slice, i_m, i_kappa, d slice,
    slice into the chunk's rows).
    """
    n_omega, n_d = spec.shape[0], spec.shape[3]
    p = start
    while p < stop:
        i_o, i_m, i_k, i_d = (int(i[0]) for i in spec.unravel(np.array([p])))
        if i_o == 0 and stop - p >= n_omega:
            lines = min((stop - p) // n_omega, n_d - i_d)  # whole lines, same (m, κ)
            run_stop = p + lines * n_omega
        else:
            lines = 1
            run_stop = min(stop, (p // n_omega + 1) * n_omega)
        o_stop = i_o + (run_stop - p) // lines
        yield (
            slice(i_o, o_stop),
            i_m,
            i_k,
            slice(i_d, i_d + lines),
            slice(p - start, run_stop - start),
        )
        p = run_stop


class MapsWriter:
    """The consolidated CF netCDF4 file at ``path``, filled chunk by chunk as results arrive.

    The sweep writes each chunk as its task finishes, so the writing overlaps the computing
    and only the last chunks and the resonance maps are left for the end; one chunk is in
    memory at a time. ``spectrum`` is stored without zlib: its full-precision amplitudes over
    many decades compress by 13 % and cost more time than every other variable together.
    """

    def __init__(self, path, spec: SweepSpec):
        self.spec = spec
        self.nc = netCDF4.Dataset(path, "w", format="NETCDF4")
        nc, nm = self.nc, spec.numerics
        sizes = dict(zip(GRID_DIMS, spec.shape, strict=True))
        sizes["order"] = _extra_size(spec, "order")
        sizes["strobe"] = _extra_size(spec, "strobe")
        sizes["peak"] = resonance_peak_count(spec)
        for dim, size in sizes.items():
            nc.createDimension(dim, size)
        coords = {a: spec.axes[a] for a in GRID_DIMS}
        coords["order"] = np.arange(sizes["order"]) / nm["record_periods"]
        coords["strobe"] = np.arange(-sizes["strobe"], 0)
        coords["peak"] = np.arange(sizes["peak"])
        for name, values in coords.items():
            var = nc.createVariable(name, values.dtype, (name,))
            var[:] = values
            units, long_name = MAP_COORDINATES[name]
            var.setncatts({"units": units, "long_name": long_name})
        self.variables = {}
        for name, (extra, dtype, units, long_name) in MAP_VARIABLES.items():
            var = nc.createVariable(
                name,
                dtype,
                (*GRID_DIMS, *extra),
                zlib=name != "spectrum",
                complevel=4,
                chunksizes=(spec.shape[0], 1, 1, 1, *(sizes[e] for e in extra)),
                fill_value=np.nan if dtype == "f8" else None,
            )
            var.setncatts({"units": units, "long_name": long_name})
            if name == "status":
                codes = sorted(status.MEANINGS)
                var.setncatts(
                    {
                        "flag_values": np.array(codes, dtype=np.int8),
                        "flag_meanings": " ".join(status.MEANINGS[c] for c in codes),
                    }
                )
            self.variables[name] = var
        self.amplitude = np.full(spec.shape, np.nan)  # for the resonance maps (small)

    def add(self, start: int, stop: int, result: dict) -> None:
        """Write the results of flat points start … stop−1."""
        for o_slice, i_m, i_k, d_slice, rows in omega_slabs(self.spec, start, stop):
            box = (o_slice, i_m, i_k, d_slice)
            shape = (d_slice.stop - d_slice.start, o_slice.stop - o_slice.start)
            for name, var in self.variables.items():
                values = result[name][rows]  # rows run d-major, ω-minor: to (ω, d, …)
                var[box] = values.reshape(*shape, *values.shape[1:]).swapaxes(0, 1)
            self.amplitude[box] = result["tip_amplitude"][rows].reshape(shape).T

    def finish(self, attrs: dict, resonances) -> None:
        """Add the resonance maps (``resonances(tip_amplitude)``) and the global attributes,
        and close the file."""
        res_omega, res_amp = resonances(self.amplitude)
        for name, values in (("resonance_omega", res_omega), ("resonance_amplitude", res_amp)):
            var = self.nc.createVariable(
                name, "f8", ("m", "kappa", "d", "peak"), zlib=True, fill_value=np.nan
            )
            var[:] = values
            units, long_name = RESONANCE_VARIABLES[name]
            var.setncatts({"units": units, "long_name": long_name})
        self.nc.setncatts(attrs)
        self.nc.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.nc.isopen():
            self.nc.close()


def resonance_peak_count(spec: SweepSpec) -> int:
    """Room for the peaks along ω: at most one per two ω values, capped at 8."""
    return max(1, min(8, spec.shape[0] // 2))
