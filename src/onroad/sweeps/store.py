"""The resumable sweep result store: a hive-partitioned Parquet table.

Layout (``data/07_model_output/sweeps/<namespace>/results.parquet/``)::

    data_fingerprint=<16 hex>/part-<time_ns>-<rand>.parquet

One row per evaluated configuration: ``config_key`` (hash of the effective parameters, see
:func:`onroad.sweeps.grid.config_keys`), one label column per factor (``stage.param``),
``loss``, ``error`` (empty when the configuration was scored) and the diagnostics. The folder is
one dataset for any Parquet reader (``pandas.read_parquet(folder)`` adds ``data_fingerprint``
from the folder names); read a single input version with
``pandas.read_parquet(folder, filters=[("data_fingerprint", "==", fp)])``.

Parts are written atomically (temporary name, then ``os.replace``), so an interrupted sweep
leaves only complete parts; a rerun skips every stored key. Results of a different input
(another data fingerprint) live in another partition and never mix. Nothing is overwritten.
"""

from __future__ import annotations

import os
import secrets
import time
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
from kedro.io import AbstractDataset

PARTITION = "data_fingerprint"


class ResultStoreError(RuntimeError):
    """The result store folder is unreadable or inconsistent."""


class ResultStore:
    """Append-only, partitioned Parquet table of sweep results."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)

    def partition(self, fingerprint: str) -> Path:
        return self.path / f"{PARTITION}={fingerprint}"

    def parts(self, fingerprint: str) -> list[Path]:
        folder = self.partition(fingerprint)
        return sorted(folder.glob("part-*.parquet")) if folder.is_dir() else []

    def fingerprints(self) -> list[str]:
        """Input versions that have results here."""
        if not self.path.is_dir():
            return []
        return sorted(p.name.split("=", 1)[1] for p in self.path.glob(f"{PARTITION}=*") if p.is_dir())

    def stored_keys(self, fingerprint: str) -> set[str]:
        """``config_key`` of every configuration already stored for this input version."""
        keys: set[str] = set()
        for part in self.parts(fingerprint):
            try:
                col = pq.read_table(part, columns=["config_key"]).column("config_key")
            except (pa.ArrowInvalid, OSError) as exc:
                raise ResultStoreError(
                    f"sweep result part {part} is unreadable ({exc}); move it away and rerun "
                    "(its configurations will be recomputed)"
                ) from exc
            keys.update(col.to_pylist())
        return keys

    def append(self, fingerprint: str, frame: pd.DataFrame) -> Path | None:
        """Write ``frame`` as a new part (atomic); returns its path (None for an empty frame)."""
        if frame.empty:
            return None
        if PARTITION in frame.columns:
            frame = frame.drop(columns=[PARTITION])
        folder = self.partition(fingerprint)
        folder.mkdir(parents=True, exist_ok=True)
        name = f"part-{time.time_ns()}-{secrets.token_hex(3)}.parquet"
        tmp = folder / f".{name}.tmp"
        frame.to_parquet(tmp, index=False)
        os.replace(tmp, folder / name)
        return folder / name

    def load(self, fingerprint: str) -> pd.DataFrame:
        """Every stored row of one input version (duplicates of a key, if any, dropped)."""
        parts = self.parts(fingerprint)
        if not parts:
            return pd.DataFrame({"config_key": pd.Series([], dtype="string"), "loss": pd.Series([], dtype=float)})
        frame = pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)
        return frame.drop_duplicates("config_key", keep="first").reset_index(drop=True)

    def clean_temporaries(self) -> int:
        """Remove half-written parts left by a killed run; returns how many."""
        n = 0
        for tmp in self.path.glob(f"{PARTITION}=*/.part-*.tmp"):
            tmp.unlink(missing_ok=True)
            n += 1
        return n


class ResultStoreDataset(AbstractDataset[None, ResultStore]):
    """Kedro dataset whose ``load()`` is a :class:`ResultStore` handle on ``path``.

    The evaluation node streams results into the handle while it runs (the point of the store:
    nothing is lost on interruption), so the dataset is read-only for Kedro.
    """

    def __init__(self, path: str, metadata: dict[str, Any] | None = None) -> None:
        self._path = Path(path)
        self.metadata = metadata

    def load(self) -> ResultStore:
        return ResultStore(self._path)

    def save(self, data: None) -> None:
        raise NotImplementedError("ResultStoreDataset is written through its ResultStore handle")

    def _exists(self) -> bool:
        return self._path.is_dir()

    def _describe(self) -> dict[str, Any]:
        return {"path": str(self._path)}

    def preview(self) -> dict[str, Any]:
        """kedro-viz: input versions and row counts."""
        store = ResultStore(self._path)
        return {fp: {"parts": len(store.parts(fp))} for fp in store.fingerprints()}
