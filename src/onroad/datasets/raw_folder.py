"""Base of the read-only datasets over one campaign sub-folder (``can/``, ``decoded/``,
``imu/``): they list the drives' files and hand a :class:`~onroad.datasets.lazy.LazyFiles` to the
ingestion nodes. Raw files are never written."""

from __future__ import annotations

from pathlib import Path, PurePosixPath
from typing import Any

from kedro.io import AbstractDataset
from kedro_datasets._typing import TablePreview

from onroad.datasets.errors import CampaignError
from onroad.datasets.lazy import LazyFiles


class RawFolderDataset(AbstractDataset[None, LazyFiles]):
    """A campaign sub-folder: subclasses implement ``load()`` and name their content."""

    CONTENT = "raw files"
    """What the folder holds, for the refusal to write it."""
    PREVIEW_COLUMN = "file"
    """Column title of the file names in the kedro-viz preview."""

    _path: PurePosixPath

    def save(self, data: None) -> None:
        raise CampaignError(f"{self._path} holds {self.CONTENT} and is never written")

    def _exists(self) -> bool:
        return Path(self._path).is_dir()

    def _describe(self) -> dict[str, Any]:
        return {"path": str(self._path)}

    def preview(self) -> TablePreview:
        """The drives and their files (kedro-viz)."""
        files = self.load()
        return TablePreview({
            "columns": ["drive", self.PREVIEW_COLUMN],
            "index": list(range(len(files))),
            "data": [[d, Path(files.paths[d]).name] for d in files],
        })
