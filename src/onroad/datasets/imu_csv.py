"""The ``imu/`` folder of a campaign: one OxTS-like CSV export per drive (same stem as the
drive), on the IMU's own clock (raw-data contract). Columns ``time`` (Unix s, IMU clock),
``speed_gnss`` (km/h), ``pitch`` (deg), ``latitude``, ``longitude`` (deg), ``altitude`` (m),
``accel_x`` (m/s^2). The ingestion node ``read_imu_exports`` checks the columns."""

from __future__ import annotations

from pathlib import Path, PurePosixPath
from typing import Any

import pandas as pd

from onroad.datasets.errors import ImuFormatError
from onroad.datasets.lazy import LazyFiles
from onroad.datasets.raw_folder import RawFolderDataset


class _CsvLoader:
    def __init__(self, sep: str, decimal: str, encoding: str):
        self.sep, self.decimal, self.encoding = sep, decimal, encoding

    def __call__(self, path: str) -> pd.DataFrame:
        try:
            return pd.read_csv(path, sep=self.sep, decimal=self.decimal, encoding=self.encoding)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
            raise ImuFormatError(
                f"{path} cannot be read as a CSV table ({str(exc).strip()}). An IMU export must "
                "be a comma-separated file with a header row (time, speed_gnss, pitch, latitude, "
                "longitude, altitude, accel_x); re-export it or remove it from imu/."
            ) from None


class ImuFolderDataset(RawFolderDataset):
    """Read-only dataset over a campaign's ``imu/`` folder (absent folder = no IMU drives).

    Args:
        path: the ``imu/`` folder.
        load_args: ``sep``, ``decimal``, ``encoding`` of the CSV files (contract: ``,`` ``.``).
        metadata: kedro-viz metadata.
    """

    CONTENT = "raw IMU exports"
    PREVIEW_COLUMN = "export"

    def __init__(self, path: str, load_args: dict[str, Any] | None = None,
                 metadata: dict[str, Any] | None = None) -> None:
        self._path = PurePosixPath(path)
        args = {"sep": ",", "decimal": ".", "encoding": "utf-8", **(load_args or {})}
        self._loader = _CsvLoader(args["sep"], args["decimal"], args["encoding"])
        self.metadata = metadata

    def load(self) -> LazyFiles:
        folder = Path(self._path)
        paths: dict[str, str] = {}
        ignored: dict[str, str] = {}
        if folder.is_dir():
            for p in sorted(folder.iterdir()):
                if not p.is_file() or p.name.startswith("."):
                    continue
                if p.suffix.lower() == ".csv":
                    paths[p.stem] = str(p)
                else:
                    ignored[p.name] = "not a .csv export"
        return LazyFiles(str(folder), paths, self._loader, ignored)
