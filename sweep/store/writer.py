"""The sweep's netCDF4 file, filled chunk by chunk (style §6).

Each finished chunk is first kept in the parts folder (``sweep.store.parts``: checksummed,
resumable), then written, as it arrives, into the single CF netCDF4 file (``MapsWriter``, on
a temporary name in the parts folder, renamed onto the store once it is complete); the parts
are removed after that.
"""

from __future__ import annotations

import math

import netCDF4
import numpy as np

from kernels import status
from sweep.spec import SweepSpec
from sweep.variables import (
    MAP_COORDINATES,
    RESONANCE_VARIABLES,
    declared_attributes,
    extra_size,
    map_variables,
    numeric_attributes,
    resonance_peak_count,
)

# HDF5 refuses chunks over 4 GiB and reads best around a MiB: the ω-extent of a variable's
# chunk is cut so that one chunk stays under this many bytes
MAX_CHUNK_BYTES = 8 * 2**20


def failed_chunk(spec: SweepSpec, start: int, stop: int) -> dict:
    """Results for points whose task raised: NaN numbers, status TASK_FAILED."""
    n = stop - start
    out = {}
    for name, v in map_variables(spec.numerics).items():
        shape = (n, *(extra_size(spec.numerics, e) for e in v.dims))
        out[name] = np.full(shape, np.nan) if v.dtype == "f8" else np.full(shape, -1, dtype=v.dtype)
    out["status"] = np.full(n, status.TASK_FAILED, dtype=np.int8)
    return out


def boxes(shape: tuple[int, ...], start: int, stop: int):
    """Split flat C-order numbers start … stop−1 over ``shape`` into boxes: at most two
    partial runs per dimension and one block of whole sub-arrays. Yields (a slice per
    dimension, the slice of the rows start … stop−1 it covers)."""
    if start >= stop:
        return
    if len(shape) == 1:
        yield (slice(start, stop),), slice(0, stop - start)
        return
    inner = math.prod(shape[1:])
    i0, r0 = divmod(start, inner)
    i1, r1 = divmod(stop, inner)

    def shifted(i: int, lo: int, hi: int):
        for sub, rows in boxes(shape[1:], lo, hi):
            offset = i * inner + lo - start
            yield (slice(i, i + 1), *sub), slice(rows.start + offset, rows.stop + offset)

    if i0 == i1:
        yield from shifted(i0, r0, r1)
        return
    if r0:
        yield from shifted(i0, r0, inner)
        i0 += 1
    if i1 > i0:
        whole = tuple(slice(0, n) for n in shape[1:])
        yield (slice(i0, i1), *whole), slice(i0 * inner - start, i1 * inner - start)
    if r1:
        yield from shifted(i1, 0, r1)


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
        dims = spec.dims
        sizes = dict(zip(dims, spec.shape, strict=True))
        for extra in ("order", "strobe", "node", "exponent", "refinement"):
            sizes[extra] = extra_size(nm, extra)
        if sizes["exponent"] == 0:
            del sizes["exponent"]  # a dimension of 0 would be netCDF's unlimited one
        if not nm.refine:
            del sizes["refinement"]
        sizes["peak"] = self.n_peaks = resonance_peak_count(spec.size("omega"))
        for dim, size in sizes.items():
            nc.createDimension(dim, size)
        coords = {a: spec.axes[a] for a in spec.axes}
        if spec.continuation:
            coords["direction"] = np.array(spec.directions, dtype=object)
        coords["order"] = np.arange(sizes["order"]) / nm.record_periods
        coords["strobe"] = np.arange(-sizes["strobe"], 0)
        coords["node"] = np.arange(sizes["node"]) / nm.M
        if "exponent" in sizes:
            coords["exponent"] = np.arange(1, sizes["exponent"] + 1)
        if "refinement" in sizes:
            coords["refinement"] = 2 ** np.arange(1, sizes["refinement"] + 1)
        # counted from 1 as exponent is: peak 1 the strongest (0 before spec format 5)
        coords["peak"] = np.arange(1, sizes["peak"] + 1)
        for name, values in coords.items():
            if values.dtype == object:
                # labels as a char array (xarray reads them back as strings), not as a
                # variable-length string: HDF5 can crash reopening a file that holds those
                # while another handle has it open (a known netCDF4-python limitation)
                width = max(len(v) for v in values)
                nc.createDimension(f"{name}_strlen", width)
                var = nc.createVariable(name, "S1", (name, f"{name}_strlen"))
                var._Encoding = "utf-8"
                var[:] = np.array(values, dtype=f"U{width}")
            else:
                var = nc.createVariable(name, values.dtype, (name,))
                var[:] = values
            var.setncatts(declared_attributes(MAP_COORDINATES[name]))
        # each point's rows arrive in exec_dims order; the file is in dims order
        self.to_file = [spec.exec_dims.index(d) for d in dims]
        self.variables = {}
        for name, v in map_variables(nm).items():
            extra_sizes = tuple(sizes[e] for e in v.dims)
            extra_bytes = np.dtype(v.dtype).itemsize * int(np.prod(extra_sizes, dtype=float))
            chunks = (omega_chunk(sizes["omega"], extra_bytes), *(1 for _ in dims[1:]))
            var = nc.createVariable(
                name,
                v.dtype,
                (*dims, *v.dims),
                zlib=v.zlib,
                complevel=4,
                chunksizes=(*chunks, *extra_sizes),
                fill_value=np.nan if v.dtype == "f8" else None,
            )
            var.setncatts(declared_attributes(v, numeric_attributes(name, nm)))
            self.variables[name] = var
        # tip_amplitude as written, for the resonance maps (8 bytes a point)
        self.amplitude = np.full(spec.shape, np.nan)
        self.unsettled = 0  # points that ran (status not fatal) but did not settle

    def add(self, start: int, stop: int, result: dict) -> None:
        """Write the results of flat points start … stop−1."""
        exec_shape = self.spec.exec_shape
        for box, rows in boxes(exec_shape, start, stop):
            shape = tuple(b.stop - b.start for b in box)
            where = tuple(box[i] for i in self.to_file)
            for name, var in self.variables.items():
                values = result[name][rows]
                values = values.reshape(*shape, *values.shape[1:])
                extra = tuple(range(len(shape), values.ndim))
                var[where] = values.transpose(*self.to_file, *extra)
            amplitude = result["tip_amplitude"][rows].reshape(shape)
            self.amplitude[where] = amplitude.transpose(*self.to_file)
        ran = ~np.isin(result["status"], status.FATAL)
        self.unsettled += int(((result["steady"] == 0) & ran).sum())

    def finish(self, attrs: dict, resonances: tuple[np.ndarray, np.ndarray]) -> None:
        """Add the resonance maps ((omega, amplitude) of ``reductions.resonance_maps``,
        each on the grid's dims but ω, and peak) and the global attributes, and close the
        file."""
        dims = (*self.spec.dims[1:], "peak")
        for name, values in zip(
            ("resonance_omega", "resonance_amplitude"), resonances, strict=True
        ):
            v = RESONANCE_VARIABLES[name]
            var = self.nc.createVariable(name, v.dtype, dims, zlib=True, fill_value=np.nan)
            var[:] = values
            var.setncatts(declared_attributes(v))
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
