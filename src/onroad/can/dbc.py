"""Loading DBC files with cantools, with a clear error and a per-process cache.

A campaign has one or a few DBC files and many recordings; the cache (keyed on path, size and
modification time) parses each DBC once per process even when every partition of a
``PartitionedDataset`` builds its own dataset object.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path

import cantools

from onroad.can.errors import DbcError


@lru_cache(maxsize=32)
def _load(path: str, _size: int, _mtime_ns: int) -> cantools.database.Database:
    try:
        db = cantools.database.load_file(path, database_format="dbc", strict=True)
    except Exception as exc:  # cantools raises many parser-specific types
        raise DbcError(
            f"DBC file {path} could not be parsed by cantools ({type(exc).__name__}: {exc}). "
            "Fix the line it names, or check that the file is a DBC (not ARXML/KCD)."
        ) from exc
    if not db.messages:
        raise DbcError(f"DBC file {path} defines no messages (no BO_ lines); use the vehicle's DBC.")
    return db


def load_dbc(path: Path | str) -> cantools.database.Database:
    """Parse one DBC file (read-only); ``DbcError`` naming the file if it is missing or broken."""
    p = Path(path)
    if not p.is_file():
        raise DbcError(f"DBC file {p} does not exist; put the vehicle's .dbc next to the recordings.")
    stat = p.stat()
    return _load(str(p.resolve()), stat.st_size, stat.st_mtime_ns)


def load_dbcs(paths: Sequence[Path | str]) -> list[cantools.database.Database]:
    """Parse several DBC files, in order (signals are searched in this order)."""
    if not paths:
        raise DbcError("No DBC file given; a CAN recording can only be decoded with its DBC.")
    return [load_dbc(p) for p in paths]
