"""The ``decoded/`` folder of a campaign: already-decoded tables read through ``columns.yml``.

Each ``decoded/<drive>.csv`` (or ``.parquet``) is one drive. ``columns.yml`` (optional) says how
to parse the CSV text (separator, decimal mark, encoding) and which columns hold which
canonical signal (see :class:`onroad.config.ColumnsSpec`). This dataset parses the files; the
ingestion node ``read_decoded_tables`` applies the column map, scale/offset and time origin.
"""

from __future__ import annotations

from pathlib import Path, PurePosixPath
from typing import Any

import pandas as pd
import yaml

from onroad.config.columns import ColumnsSpec, parse_columns
from onroad.datasets.errors import CampaignError, DecodedTableError
from onroad.datasets.lazy import LazyFiles
from onroad.datasets.raw_folder import RawFolderDataset

TABLE_SUFFIXES = (".csv", ".parquet")
COLUMNS_FILE = "columns.yml"


class _TableLoader:
    """Picklable ``loader(path) -> DataFrame`` with the CSV options of ``columns.yml``."""

    def __init__(self, spec: ColumnsSpec):
        self.spec = spec

    def __call__(self, path: str) -> pd.DataFrame:
        p = Path(path)
        try:
            if p.suffix.lower() == ".parquet":
                return pd.read_parquet(p)
            o = self.spec.csv
            return pd.read_csv(p, sep=o.sep, decimal=o.decimal, encoding=o.encoding,
                               skiprows=o.skiprows, low_memory=False)
        except (UnicodeDecodeError, LookupError) as exc:
            raise DecodedTableError(
                f"{p} cannot be decoded with encoding {self.spec.csv.encoding!r} ({exc}). Set "
                "`csv: {encoding: ...}` in decoded/columns.yml to the file's encoding "
                "(e.g. latin-1, utf-8-sig)."
            ) from None
        except (pd.errors.ParserError, pd.errors.EmptyDataError, OSError, ValueError) as exc:
            raise DecodedTableError(
                f"{p} cannot be read as a table ({str(exc).strip()}). Check the separator and "
                "decimal mark in decoded/columns.yml (`csv: {sep: ';', decimal: ','}`) and that "
                "the file is complete."
            ) from None


class DecodedTablesDataset(RawFolderDataset):
    """Read-only dataset over a campaign's ``decoded/`` folder.

    Args:
        path: the ``decoded/`` folder (may be absent: then no decoded drives).
        metadata: kedro-viz metadata.

    ``load()`` returns :class:`LazyFiles` with ``extras["spec"]`` (the validated
    :class:`ColumnsSpec`, defaults when ``columns.yml`` is absent) and ``extras["columns_file"]``;
    ``load(drive)`` returns the parsed table with its own column names.
    """

    CONTENT = "raw tables"
    PREVIEW_COLUMN = "table"

    def __init__(self, path: str, metadata: dict[str, Any] | None = None) -> None:
        self._path = PurePosixPath(path)
        self.metadata = metadata

    def load(self) -> LazyFiles:
        folder = Path(self._path)
        cols_file = folder / COLUMNS_FILE
        raw = None
        if cols_file.is_file():
            try:
                raw = yaml.safe_load(cols_file.read_text(encoding="utf-8"))
            except yaml.YAMLError as exc:
                raise CampaignError(
                    f"{cols_file} is not valid YAML: {exc}. Fix the syntax and run again."
                ) from None
        spec = parse_columns(raw, cols_file)
        paths: dict[str, str] = {}
        ignored: dict[str, str] = {}
        dups: dict[str, list[str]] = {}
        if folder.is_dir():
            for p in sorted(folder.iterdir()):
                if not p.is_file() or p.name == COLUMNS_FILE or p.name.startswith("."):
                    continue
                if p.suffix.lower() not in TABLE_SUFFIXES:
                    ignored[p.name] = f"not a table {TABLE_SUFFIXES}"
                    continue
                if p.stem in paths:
                    dups.setdefault(p.stem, [paths[p.stem]]).append(str(p))
                    continue
                paths[p.stem] = str(p)
        return LazyFiles(str(folder), paths, _TableLoader(spec), ignored,
                         {"spec": spec, "columns_file": str(cols_file) if raw is not None else None,
                          "duplicates": dups})
