"""Loading DBC files with cantools, with a clear error and a per-process cache.

A campaign has one or a few DBC files and many recordings; the cache (keyed on path, size and
modification time) parses each DBC once per process even when every partition of a
``PartitionedDataset`` builds its own dataset object. A DBC that fails only cantools' strict
layout checks (overlapping signals, a signal beyond its message) is used with a warning.
"""

from __future__ import annotations

from collections.abc import Sequence
import logging
from functools import lru_cache
from pathlib import Path

import cantools

from onroad.can.errors import DbcError

log = logging.getLogger(__name__)


@lru_cache(maxsize=32)
def _load(path: str, _size: int, _mtime_ns: int) -> cantools.database.Database:
    try:
        db = cantools.database.load_file(path, database_format="dbc", strict=True,
                                         encoding=_encoding(path))
    except Exception as exc:  # cantools raises many parser-specific types
        db = _lenient(path, exc)
    if not db.messages:
        raise DbcError(f"DBC file {path} defines no messages (no BO_ lines); use the vehicle's DBC.")
    return db


def _encoding(path: str) -> str:
    """UTF-8 where the file decodes as UTF-8, else cp1252 (the Vector tools' encoding, and
    cantools' default): a UTF-8 DBC with ``ä`` in a name then matches a UTF-8 signal_map.yml."""
    try:
        Path(path).read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        return "cp1252"
    return "utf-8"


def _lenient(path: str, strict_error: Exception) -> cantools.database.Database:
    """The DBC parsed without cantools' strict layout checks, when only those failed.

    Real DBCs often carry a layout defect in some message (two signals sharing bits, a signal
    beyond the message length), which cantools' strict mode refuses for the whole file. Every
    signal is decoded from its own start bit and length (:mod:`onroad.can.layout`), so the
    file is used and the defect is logged once, naming it; a file that does not parse at all
    stays a :class:`DbcError`."""
    try:
        db = cantools.database.load_file(path, database_format="dbc", strict=False,
                                         encoding=_encoding(path))
    except Exception as exc:
        raise DbcError(
            f"DBC file {path} could not be parsed by cantools ({type(exc).__name__}: {exc}). "
            "Fix the line it names, or check that the file is a DBC (not ARXML/KCD)."
        ) from exc
    log.warning("DBC file %s: %s It is used without cantools' strict layout checks; the "
                "signals it names decode from their own bits, so check them if signal_map.yml "
                "uses them.", path, str(strict_error).strip().removeprefix("DBC: ").strip('"'))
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
