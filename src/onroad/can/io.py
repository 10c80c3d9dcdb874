"""Read and write CAN recordings by file suffix: ``.blf .asc .log .trc .mf4``.

Every reader returns absolute timestamps (Unix epoch seconds on the logger's clock) and keeps
the frames in file order: duplicated or non-monotonic timestamps are *kept* as logged (the
ingestion step sorts, de-duplicates and counts them). A truncated or corrupt file is not an
exception: the readable frames are returned with ``truncated=True`` and a ``problem`` sentence
that says where the file broke. Raw files are opened read-only and never modified.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from onroad.can import blf, text
from onroad.can.errors import RecordingError
from onroad.can.frames import FrameBatch

SUFFIXES: tuple[str, ...] = (".blf", ".asc", ".log", ".trc", ".mf4")
"""Recording formats, by file suffix (lower case)."""


@dataclass
class RecordingRead:
    """What a reader found in one recording.

    Attributes:
        frames: the readable CAN data frames (remote and error frames are dropped).
        n_expected: data frames the file's own header announces (BLF: the header's object
            count minus the non-frame objects read; MF4: the CAN_DataFrame sample count), or
            None when the format has no such count (ASC, log, TRC) or the header was never
            finalised by the logger.
        truncated: the file ended early or is corrupt; ``frames`` holds what was readable.
        problem: a sentence naming the file, where it broke and what to do; None if intact.
    """

    frames: FrameBatch
    n_expected: int | None
    truncated: bool
    problem: str | None


def _suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise RecordingError(
            f"Recording {path} has the suffix {path.suffix or '(none)'!r}, which is not a CAN "
            f"recording format this project reads ({', '.join(SUFFIXES)}). Convert it to one "
            "of these (e.g. with the logger's export tool) or move it out of the can/ folder."
        )
    return suffix


def _mf4():
    from onroad.can import mf4  # asammdf is imported only when an MF4 file is used

    return mf4


_WRITERS: dict[str, Callable[[Path, FrameBatch], None]] = {
    ".blf": blf.write_blf,
    ".asc": text.write_asc,
    ".log": text.write_log,
    ".trc": text.write_trc,
    ".mf4": lambda path, frames: _mf4().write_mf4(path, frames),
}


def write_recording(path: Path, frames: FrameBatch) -> None:
    """Write ``frames`` (in their order, timestamps as given) in the format of ``path``'s suffix.

    The parent folder is created. An existing file is replaced (writers produce new synthetic
    recordings; raw campaign files are only ever read).
    """
    path = Path(path)
    suffix = _suffix(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    _WRITERS[suffix](path, frames)


def _problem_sentence(path: Path, where: str, n_read: int) -> str:
    return (
        f"Recording {path} is truncated or corrupt: {where}. The {n_read} frames before that "
        "point were read and are used; re-copy or re-export the file from the logger to "
        "recover the rest."
    )


def read_recording(path: Path) -> RecordingRead:
    """Read one recording (read-only) into a :class:`RecordingRead`.

    Raises:
        RecordingError: the file does not exist, has an unknown suffix, is not a recording of
            its format, or holds no CAN data frame at all (nothing readable).
    """
    path = Path(path)
    suffix = _suffix(path)
    if not path.is_file():
        raise RecordingError(f"Recording {path} does not exist or is not a file; check the path.")
    if path.stat().st_size == 0:
        raise RecordingError(
            f"Recording {path} is empty (0 bytes) and contains no CAN data frames. The logger "
            "did not write it or the copy failed; replace it with a good copy or remove it."
        )
    n_expected: int | None = None
    try:
        if suffix == ".blf":
            res = blf.read_blf(path)
            frames, where = res.frames, res.problem
            if res.object_count is not None:
                n_objects = len(frames) + res.non_frame_objects
                counted = res.object_count
                if counted == n_objects + res.containers:  # this writer counted the containers
                    counted = n_objects
                n_expected = counted - res.non_frame_objects
                if len(frames) < n_expected:
                    count = (
                        f"the header announces {res.object_count} objects but only "
                        f"{n_objects} are in the file"
                    )
                    where = f"{where}; {count}" if where else count
        elif suffix == ".mf4":
            res4 = _mf4().read_mf4(path)
            frames, where, n_expected = res4.frames, res4.problem, res4.n_expected
        else:
            reader = {".asc": text.read_asc, ".log": text.read_log, ".trc": text.read_trc}[suffix]
            rt = reader(path)
            frames, where = rt.frames, rt.problem
    except RecordingError:
        raise
    except Exception as exc:  # a parser failure deep inside a library: name the file
        raise RecordingError(
            f"Recording {path} could not be read as {suffix[1:].upper()} ({type(exc).__name__}: "
            f"{exc}). Check that the file really is a {suffix} recording and is not damaged."
        ) from exc
    if len(frames) == 0 and where:
        raise RecordingError(
            f"Recording {path} is truncated or corrupt and no CAN data frame could be read from "
            f"it: {where}. Re-copy or re-export the file from the logger, or remove it from the "
            "campaign."
        )
    if len(frames) == 0:
        raise RecordingError(
            f"Recording {path} contains no CAN data frames. The logger may not have "
            "been connected to the bus or the file is damaged; remove it from the campaign or "
            "replace it with a good copy."
        )
    problem = _problem_sentence(path, where, len(frames)) if where else None
    return RecordingRead(frames=frames, n_expected=n_expected, truncated=where is not None, problem=problem)
