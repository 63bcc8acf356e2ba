"""The sweep's netCDF4 file, filled chunk by chunk (GUIDE practice 6).

Each finished chunk is first kept in the parts folder (``sweep.parts``: checksummed,
resumable), then written, as it arrives, into the single CF netCDF4 file (``MapsWriter``, on
a temporary name in the parts folder, renamed onto the store once it is complete); the parts
are removed after that.
"""

from __future__ import annotations

import netCDF4
import numpy as np

from kernels import status
from sweep.grid import SweepSpec
from sweep.reductions import resonance_peak_count
from sweep.variables import (
    GRID_DIMS,
    MAP_COORDINATES,
    MAP_VARIABLES,
    RESONANCE_VARIABLES,
    extra_size,
)

# HDF5 refuses chunks over 4 GiB and reads best around a MiB: the ω-extent of a variable's
# chunk is cut so that one chunk stays under this many bytes
MAX_CHUNK_BYTES = 8 * 2**20


def failed_chunk(spec: SweepSpec, start: int, stop: int) -> dict:
    """Results for points whose task raised: NaN numbers, status TASK_FAILED."""
    n = stop - start
    out = {}
    for name, (extra, dtype, _, _) in MAP_VARIABLES.items():
        shape = (n, *(extra_size(spec.numerics, e) for e in extra))
        out[name] = np.full(shape, np.nan) if dtype == "f8" else np.full(shape, -1, dtype=dtype)
    out["status"] = np.full(n, status.TASK_FAILED, dtype=np.int8)
    return out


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
        sizes["order"] = extra_size(nm, "order")
        sizes["strobe"] = extra_size(nm, "strobe")
        sizes["peak"] = self.n_peaks = resonance_peak_count(spec.shape[0])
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
            extra_sizes = tuple(sizes[e] for e in extra)
            extra_bytes = np.dtype(dtype).itemsize * int(np.prod(extra_sizes, dtype=float))
            var = nc.createVariable(
                name,
                dtype,
                (*GRID_DIMS, *extra),
                zlib=name != "spectrum",
                complevel=4,
                chunksizes=(omega_chunk(spec.shape[0], extra_bytes), 1, 1, 1, *extra_sizes),
                fill_value=np.nan if dtype == "f8" else None,
            )
            var.setncatts({"units": units, "long_name": long_name})
            if name == "status":
                codes = sorted(status.MEANINGS)
                var.setncatts(
                    {
                        "flag_values": np.array(codes, dtype=np.int8),
                        "flag_meanings": " ".join(status.MEANINGS[c] for c in codes),
                        "comment": "; ".join(status.explain(c) for c in codes),
                    }
                )
            self.variables[name] = var
        # tip_amplitude as written, for the resonance maps (8 bytes a point)
        self.amplitude = np.full(spec.shape, np.nan)

    def add(self, start: int, stop: int, result: dict) -> None:
        """Write the results of flat points start … stop−1."""
        for o_slice, i_m, i_k, d_slice, rows in omega_slabs(self.spec, start, stop):
            box = (o_slice, i_m, i_k, d_slice)
            shape = (d_slice.stop - d_slice.start, o_slice.stop - o_slice.start)
            for name, var in self.variables.items():
                values = result[name][rows]  # rows run d-major, ω-minor: to (ω, d, …)
                var[box] = values.reshape(*shape, *values.shape[1:]).swapaxes(0, 1)
            self.amplitude[box] = result["tip_amplitude"][rows].reshape(shape).T

    def finish(self, attrs: dict, resonances: tuple[np.ndarray, np.ndarray]) -> None:
        """Add the resonance maps ((omega, amplitude) of ``reductions.resonance_maps``,
        each (m, kappa, d, peak)) and the global attributes, and close the file."""
        for name, values in zip(
            ("resonance_omega", "resonance_amplitude"), resonances, strict=True
        ):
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


def omega_chunk(n_omega: int, bytes_per_omega: int) -> int:
    """Values of ω in one HDF5 chunk: the whole axis, or as many as MAX_CHUNK_BYTES holds."""
    return max(1, min(n_omega, MAX_CHUNK_BYTES // max(bytes_per_omega, 1)))
