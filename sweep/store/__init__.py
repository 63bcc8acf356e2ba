"""Files on disk and what they guarantee: atomic, locked, resumable writes, provenance,
and the code hash that decides whether a kept chunk may be reused.

- ``files``: atomic netCDF4 writes, the lock, the one ``overwrite`` guard;
- ``lineage``: provenance, history lines and the git revision;
- ``code``: the hash of every file of the computing code;
- ``manifest``: the parts folder's checksummed manifest;
- ``parts``: finished chunks kept until the file is complete;
- ``writer``: the maps' netCDF file filled chunk by chunk;
- ``cycle``: a store's life cycle around ``sweep.run`` (resume, stale, interrupted);
- ``read``: a sweep file opened back as its spec, and one point located in it."""

from sweep.faces import lazy

# name → the module of this wing that defines it, loaded when the name is first used
_FACE = {
    **dict.fromkeys(
        ("code_hash", "PACKAGE_FOLDER"),
        "code",
    ),
    **dict.fromkeys(
        (
            "file_attributes",
            "finished_here",
            "finished_store",
            "KeptChunks",
            "STORE_BESIDE",
            "warn_if_disk_short",
            "warn_if_not_ok",
            "warn_if_unsettled",
            "writing_store",
        ),
        "cycle",
    ),
    **dict.fromkeys(
        (
            "atomic_path",
            "check_writable",
            "held_interrupts",
            "name_limits",
            "open_netcdf",
            "shown_path",
            "store_lock",
            "write_netcdf",
            "writing",
        ),
        "files",
    ),
    **dict.fromkeys(
        ("call_text", "history_line", "provenance", "state_source"),
        "lineage",
    ),
    **dict.fromkeys(
        ("check_store_path", "ChunkStore", "parts_of"),
        "parts",
    ),
    **dict.fromkeys(
        ("locate", "open_sweep", "point_start", "sweep_spec"),
        "read",
    ),
    **dict.fromkeys(
        ("failed_chunk", "MapsWriter"),
        "writer",
    ),
}
_MODULES = ("code",)  # modules of the wing exported as themselves

__all__ = sorted([*_FACE, *_MODULES])
__getattr__, __dir__ = lazy(__name__, _FACE, _MODULES)
