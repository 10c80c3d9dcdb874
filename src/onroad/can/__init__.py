"""onroad.can: CAN recordings -> frames -> decoded signals (vectorised, cantools as reference).

``frames``: the columnar :class:`FrameBatch`; ``encode``: physical values -> frames;
``io``: readers/writers per format (BLF, ASC, candump log, TRC, MF4) with truncation checks;
``dbc``: DBC loading; ``signal_map``: canonical names -> DBC signals; ``decode``: the
vectorised decoder; ``mf4``: MDF4 bus logging (also through asammdf's extract_bus_logging).
"""

from onroad.can.dbc import load_dbc, load_dbcs
from onroad.can.decode import DecodedSignal, VectorDecoder
from onroad.can.encode import encode_signals
from onroad.can.errors import CanError, DbcError, EncodeError, RecordingError, SignalMapError
from onroad.can.frames import FrameBatch
from onroad.can.io import SUFFIXES, RecordingRead, read_recording, write_recording
from onroad.can.signal_map import CANONICAL_UNITS, SignalRef, load_signal_map

__all__ = [
    "CANONICAL_UNITS", "SUFFIXES", "CanError", "DbcError", "DecodedSignal", "EncodeError", "FrameBatch",
    "RecordingError", "RecordingRead", "SignalMapError", "SignalRef", "VectorDecoder", "encode_signals",
    "load_dbc", "load_dbcs", "load_signal_map", "read_recording", "write_recording",
]
