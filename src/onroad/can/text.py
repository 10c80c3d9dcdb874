"""Text recordings: Vector ASC, candump ``.log`` and PEAK TRC (v2.x) writers and readers.

The layouts are python-can's (``can.io.asc``, ``can.io.canutils``, ``can.io.trc``) and the tests
read these writers' files with python-can's readers. Own code is used because python-can's
text writers clamp non-monotonic timestamps to the previous one and its ASC writer stores the
start time with millisecond resolution while writing relative times from the exact first
timestamp; and because python-can's text readers skip malformed lines silently, whereas a
recording that was cut off mid-line has to be reported with the line number.

Absolute time: ASC stores a start date (local time, millisecond resolution; the measurement
start is written as the earliest timestamp floored to the millisecond so that relative times
stay exact to the microsecond); candump logs store Unix seconds per line; TRC stores
``$STARTTIME`` in days since 1899-12-30 (UTC) and per-frame offsets in milliseconds.
Remote and error frames are not data frames and are skipped.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from datetime import datetime, timedelta, timezone
from pathlib import Path

import numpy as np
from can.util import dlc2len, len2dlc

from onroad.can.errors import RecordingError
from onroad.can.frames import CLASSIC_WIDTH, FD_WIDTH, FrameBatch

_ASC_DATE = "%a %b %d %H:%M:%S.{ms:03d} %Y"
_ASC_FORMATS = ("%m %d %I:%M:%S.%f %p %Y", "%m %d %I:%M:%S %p %Y", "%m %d %H:%M:%S.%f %Y", "%m %d %H:%M:%S %Y")
_MONTHS = {m: i + 1 for i, m in enumerate("Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec".split())}
_MONTHS.update({"Mär": 3, "Mai": 5, "Okt": 10, "Dez": 12})
_TRC_EPOCH = datetime(1899, 12, 30, tzinfo=timezone.utc)
_FRAME_START = re.compile(r"^\s*\d+\.\d*(\s|$)")
_ASC_ID = re.compile(r"^[0-9A-Fa-f]+[xX]?$")


@dataclass
class TextRead:
    frames: FrameBatch
    problem: str | None = None
    bad_lines: list[int] = field(default_factory=list)  # 1-based numbers of malformed lines


class _Acc:
    """Accumulates parsed frames into flat lists, then one numpy conversion at the end."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.ident: list[int] = []
        self.ext: list[bool] = []
        self.payload: list[bytes] = []
        self.channel: int | None = None

    def add(self, t: float, ident: int, ext: bool, payload: bytes, channel: int = 0) -> None:
        self.t.append(t)
        self.ident.append(ident)
        self.ext.append(ext)
        self.payload.append(payload)
        if self.channel is None:
            self.channel = channel

    def pop(self) -> None:
        for column in (self.t, self.ident, self.ext, self.payload):
            column.pop()

    def batch(self) -> FrameBatch:
        n = len(self.t)
        dlc = np.fromiter((len(p) for p in self.payload), dtype=np.uint8, count=n)
        width = CLASSIC_WIDTH if n == 0 or dlc.max() <= CLASSIC_WIDTH else FD_WIDTH
        flat = b"".join(p.ljust(width, b"\x00") for p in self.payload)
        return FrameBatch(
            timestamp_s=np.asarray(self.t, dtype=np.float64),
            arbitration_id=np.asarray(self.ident, dtype=np.uint32),
            is_extended_id=np.asarray(self.ext, dtype=bool),
            dlc=dlc,
            data=np.frombuffer(flat, dtype=np.uint8).reshape(n, width),
            channel=self.channel or 0,
        )


def _problem(bad: list[tuple[int, str]], n_lines: int) -> str | None:
    """One sentence on the malformed lines (1-based numbers), or None."""
    if not bad:
        return None
    if len(bad) == 1 and bad[0][0] == n_lines:
        return f"line {n_lines} (the last line) is cut off: {bad[0][1]!r}"
    msg = f"line {bad[0][0]} cannot be parsed: {bad[0][1]!r}"
    if len(bad) > 1:
        msg += f"; {len(bad)} malformed lines in total (last: line {bad[-1][0]}) were skipped"
    return msg


def _lines(path: Path) -> list[str]:
    with open(path, encoding="utf-8", errors="replace", newline=None) as fh:
        return fh.read().split("\n")


# ----------------------------------------------------------------------------- candump .log
def write_log(path: Path, frames: FrameBatch, interface: str = "can0") -> None:
    """candump ``-L`` format: ``(1600000000.123456) can0 123#DEADBEEF`` (``##`` for CAN FD)."""
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        for i in range(len(frames)):
            ident = int(frames.arbitration_id[i])
            sid = f"{ident:08X}" if frames.is_extended_id[i] else f"{ident:03X}"
            sep = "##1" if frames.dlc[i] > CLASSIC_WIDTH else "#"
            fh.write(f"({frames.timestamp_s[i]:.6f}) {interface} {sid}{sep}{frames.payload_bytes(i).hex().upper()}\n")


def read_log(path: Path) -> TextRead:
    acc, bad = _Acc(), []
    lines = _lines(path)
    for no, line in enumerate(lines, start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        try:
            ts, _iface, frame = s.split()[:3]
            if ts[0] != "(" or ts[-1] != ")":
                raise ValueError
            sid, _, rest = frame.partition("#")
            if rest.startswith("R") or not sid:
                continue  # remote frame
            ident = int(sid, 16)
            if ident & 0x2000_0000:
                continue  # error frame (CAN_ERR_FLAG)
            if rest.startswith("#"):
                rest = rest[2:]
            payload = bytes.fromhex(rest)
            if len(payload) > FD_WIDTH:
                raise ValueError
            acc.add(float(ts[1:-1]), ident & 0x1FFF_FFFF, len(sid) > 3, payload)
        except (ValueError, IndexError):
            bad.append((no, s[:80]))
    n = len(lines) - (1 if lines and lines[-1] == "" else 0)
    if lines and lines[-1].strip() and (not bad or bad[-1][0] != n) and acc.t:
        # candump ends every line with a newline; a last line without one was cut while being
        # written, and a cut hex payload can still look like a shorter valid frame: drop it
        acc.pop()
        bad.append((n, lines[-1].strip()[:80]))
    return TextRead(acc.batch(), _problem(bad, n), [b for b, _ in bad])


# ----------------------------------------------------------------------------- Vector ASC
def _asc_date(t: float) -> str:
    dt = datetime.fromtimestamp(t)
    return dt.strftime(_ASC_DATE.format(ms=dt.microsecond // 1000))


def parse_asc_date(text: str) -> float:
    """An ASC ``date``/``Begin Triggerblock`` string (local time) -> Unix seconds."""
    parts = text.split()
    if parts and parts[0][:3].isalpha() and len(parts) > 4:
        parts = parts[1:]  # drop the weekday
    if parts:
        parts[0] = f"{_MONTHS.get(parts[0], parts[0])}"
    s = " ".join(parts)
    for fmt in _ASC_FORMATS:
        try:
            return datetime.strptime(s, fmt).timestamp()
        except ValueError:
            continue
    raise ValueError(f"unrecognised ASC date {text!r}")


def write_asc(path: Path, frames: FrameBatch) -> None:
    """Vector ASC (hex base, absolute timestamps relative to the trigger block start)."""
    start = float(np.floor(frames.timestamp_s.min() * 1000.0) / 1000.0) if len(frames) else 0.0
    date = _asc_date(start)
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write(f"date {date}\nbase hex  timestamps absolute\ninternal events logged\n// version 9.0.0\n")
        fh.write(f"Begin Triggerblock {date}\n{0.0: 9.6f} Start of measurement\n")
        for i in range(len(frames)):
            rel = frames.timestamp_s[i] - start
            sid = f"{int(frames.arbitration_id[i]):X}" + ("x" if frames.is_extended_id[i] else "")
            dlc = int(frames.dlc[i])
            data = frames.payload_bytes(i).hex(" ").upper()
            ch = frames.channel + 1
            if dlc > CLASSIC_WIDTH:
                fh.write(f"{rel: 9.6f} CANFD {ch:>3} Rx   {sid:>8}  {'':>32} 1 0 {len2dlc(dlc):x} {dlc:>2} {data} "
                         f"{0:>8} {0:>4} {0x3000:>8X} {0:>8} {0:>8} {0:>8} {0:>8} {0:>8}\n")
            else:
                fh.write(f"{rel: 9.6f} {ch}  {sid:<15} Rx   d {dlc:x} {data}\n")
        fh.write("End TriggerBlock\n")


def read_asc(path: Path) -> TextRead:
    acc, bad = _Acc(), []
    lines = _lines(path)
    start, base, ended = 0.0, 16, False
    for no, line in enumerate(lines, start=1):
        s = line.strip()
        if not s:
            continue
        low = s.lower()
        if low.startswith("date "):
            try:
                start = parse_asc_date(s[5:])
            except ValueError:
                bad.append((no, s[:80]))
            continue
        if low.startswith("base "):
            base = 10 if low.split()[1] == "dec" else 16
            continue
        if low.startswith("begin triggerblock"):
            try:
                start = parse_asc_date(s[len("begin triggerblock"):])
            except ValueError:
                pass  # keep the date header
            continue
        if low.startswith("end triggerblock"):
            ended = True
            continue
        if not _FRAME_START.match(line):
            continue  # header, comment, or an event line without timestamp
        tok = s.split()
        try:
            rel = float(tok[0])
            if len(tok) < 2:
                raise ValueError
            if tok[1] == "CANFD":
                ch, rest = tok[2], tok[4:]
                if not ch.isdigit() or (rest and rest[0].lower() == "errorframe"):
                    continue
                sid = rest[0]
                if not rest[1].isdigit():
                    rest = rest[1:]  # symbolic name
                length = int(rest[4])
                data = rest[5 : 5 + length]
                if length == 0:
                    continue  # remote frame
            elif tok[1].isdigit():
                ch, sid = tok[1], tok[2]
                if not _ASC_ID.match(sid):
                    continue  # ErrorFrame, Statistic:, J1939 and other events of the channel
                kind = tok[4].lower()
                if kind == "r":
                    continue  # remote frame
                if kind != "d":
                    raise ValueError
                length = min(dlc2len(int(tok[5], base)), CLASSIC_WIDTH)
                data = tok[6 : 6 + length]
            else:
                continue  # statistics, J1939, ...
            if len(data) < length:
                raise ValueError
            ext = sid[-1].lower() == "x"
            ident = int(sid[:-1] if ext else sid, base)
            acc.add(start + rel, ident, ext, bytes(int(b, base) for b in data), int(ch) - 1)
        except (ValueError, IndexError):
            bad.append((no, s[:80]))
    n = len(lines) - (1 if lines and lines[-1] == "" else 0)
    problem = _problem(bad, n)
    if problem is None and acc.t and not ended:
        problem = f"the file ends after line {n} without 'End TriggerBlock' (recording cut off)"
    return TextRead(acc.batch(), problem, [b for b, _ in bad])


# ----------------------------------------------------------------------------- PEAK TRC
def write_trc(path: Path, frames: FrameBatch) -> None:
    """PEAK TRC version 2.1 (``$STARTTIME`` = first timestamp, offsets in ms with 1 µs)."""
    start = float(frames.timestamp_s.min()) if len(frames) else 0.0
    days = (datetime.fromtimestamp(start, timezone.utc) - _TRC_EPOCH) / timedelta(days=1)
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write(f";$FILEVERSION=2.1\n;$STARTTIME={days!r}\n;$COLUMNS=N,O,T,B,I,d,R,L,D\n;\n")
        fh.write(f";   Start time: {datetime.fromtimestamp(start, timezone.utc)}\n;   Generated by onroad\n")
        fh.write(";---+-- ------+------ +- +- --+----- +- +- +--- +- -- -- -- -- -- -- --\n")
        for i in range(len(frames)):
            ident = int(frames.arbitration_id[i])
            sid = f"{ident:08X}" if frames.is_extended_id[i] else f"{ident:04X}"
            dlc = int(frames.dlc[i])
            kind, code = ("FB", len2dlc(dlc)) if dlc > CLASSIC_WIDTH else ("DT", dlc)
            data = frames.payload_bytes(i).hex(" ").upper()
            off_ms = (frames.timestamp_s[i] - start) * 1000.0
            fh.write(f"{i + 1:>7} {off_ms:13.3f} {kind} {frames.channel + 1:>2} {sid:>8} Rx -  {code:<4} {data}\n")


def read_trc(path: Path) -> TextRead:
    """TRC 2.0/2.1 with own line checks; older versions through python-can's ``TRCReader``."""
    lines = _lines(path)
    version, start, columns = None, None, None
    for line in lines:
        s = line.strip()
        if not s.startswith(";"):
            if s:
                break
            continue
        if s.startswith(";$FILEVERSION="):
            version = s.split("=", 1)[1].strip()
        elif s.startswith(";$STARTTIME="):
            start = (_TRC_EPOCH + timedelta(days=float(s.split("=", 1)[1]))).timestamp()
        elif s.startswith(";$COLUMNS="):
            columns = {c: i for i, c in enumerate(s.split("=", 1)[1].strip().split(","))}
    if version in (None, "1.0") or start is None:
        raise RecordingError(
            f"Recording {path} is a TRC file of version {version or '1.0 (no $FILEVERSION)'} "
            "without a $STARTTIME header, so its frames have no absolute time and cannot be put on "
            "the logger's clock. Export it again from PCAN-View as TRC 1.1 or newer."
        )
    if version not in ("2.0", "2.1") or columns is None:
        return _read_trc_python_can(path)
    acc, bad = _Acc(), []
    c_o, c_t, c_i, c_d = columns["O"], columns["T"], columns["I"], columns["D"]
    c_l = columns.get("L", columns.get("l"))
    length_col_is_bytes = "l" in columns
    c_b = columns.get("B")
    for no, line in enumerate(lines, start=1):
        s = line.strip()
        if not s or s.startswith(";"):
            continue
        tok = s.split()
        try:
            kind = tok[c_t]
            if kind not in ("DT", "FD", "FB", "FE", "BI"):
                continue  # RR (remote), ER (error), EV (event), ...
            code = int(tok[c_l])
            length = code if length_col_is_bytes else (dlc2len(code) if kind != "DT" else min(code, 8))
            data = tok[c_d : c_d + length]
            if len(data) < length:
                raise ValueError
            sid = tok[c_i]
            chan = int(tok[c_b]) - 1 if c_b is not None else 0
            acc.add((start or 0.0) + float(tok[c_o]) / 1000.0, int(sid, 16), len(sid) > 4,
                    bytes.fromhex("".join(data)), chan)
        except (ValueError, IndexError):
            bad.append((no, s[:80]))
    n = len(lines) - (1 if lines and lines[-1] == "" else 0)
    return TextRead(acc.batch(), _problem(bad, n), [b for b, _ in bad])


def _read_trc_python_can(path: Path) -> TextRead:
    import can

    acc = _Acc()
    with can.TRCReader(str(path)) as reader:
        for m in reader:
            if m.is_error_frame or m.is_remote_frame:
                continue
            acc.add(m.timestamp, m.arbitration_id, m.is_extended_id, bytes(m.data), int(m.channel or 1) - 1)
    return TextRead(acc.batch())
