"""Lazily loaded per-drive files: what the campaign datasets hand to the ingestion nodes.

Like Kedro's ``PartitionedDataset``, a dataset returns the list of files and a loader; the node
loads one drive at a time (so a 40 h campaign never sits in memory as raw objects).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any


@dataclass
class LazyFiles:
    """Files of one campaign sub-folder, by drive name.

    Attributes:
        folder: the folder (absolute path as text).
        paths: drive name -> file path.
        loader: ``loader(path) -> data`` for one file.
        ignored: files in the folder that are not drives (with the reason).
        extras: folder-level content (DBC files, map, columns spec, ...).
    """

    folder: str
    paths: dict[str, str]
    loader: Callable[[str], Any] | None = None
    ignored: dict[str, str] = field(default_factory=dict)
    extras: dict[str, Any] = field(default_factory=dict)

    def load(self, drive: str) -> Any:
        """Load the file of ``drive``."""
        if self.loader is None:
            raise RuntimeError(f"no loader for the files of {self.folder}")
        return self.loader(self.paths[drive])

    def __iter__(self) -> Iterator[str]:
        return iter(sorted(self.paths))

    def __len__(self) -> int:
        return len(self.paths)

    def __contains__(self, drive: object) -> bool:
        return drive in self.paths

    def __getstate__(self) -> dict[str, Any]:
        return dict(self.__dict__)
