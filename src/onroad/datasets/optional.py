"""A YAML file of the campaign that may be absent (``drives.yml``) or must exist
(``vehicle.yml``), read-only; and a versioned JSON result with a default before its first run."""

from __future__ import annotations

import json
from pathlib import Path, PurePosixPath
from typing import Any

import yaml
from kedro_datasets._typing import JSONPreview
from kedro_datasets.json import JSONDataset
from kedro.io import AbstractDataset

from onroad.datasets.errors import CampaignError


class OptionalYAMLDataset(AbstractDataset[None, Any]):
    """Loads a YAML document; an absent file gives ``default`` (or a clear error if
    ``required``). Raw files are never written.

    Args:
        filepath: the YAML file.
        required: raise :class:`CampaignError` naming the file when it is absent.
        default: value when the file is absent (and not required).
        metadata: kedro-viz metadata.
    """

    def __init__(self, filepath: str, required: bool = False, default: Any = None,
                 metadata: dict[str, Any] | None = None) -> None:
        self._filepath = PurePosixPath(filepath)
        self._required = required
        self._default = default
        self.metadata = metadata

    def load(self) -> Any:
        path = Path(self._filepath)
        if not path.is_file():
            if self._required:
                raise CampaignError(
                    f"{path} is missing. Every campaign folder needs this file (see the raw-data "
                    "contract); check `raw_dir` (kedro run --params raw_dir=/path/to/campaign)."
                )
            return self._default
        try:
            with path.open(encoding="utf-8") as fh:
                return yaml.safe_load(fh)
        except yaml.YAMLError as exc:
            where = getattr(exc, "problem_mark", None)
            at = f" at line {where.line + 1}, column {where.column + 1}" if where else ""
            raise CampaignError(
                f"{path} is not valid YAML{at}: {getattr(exc, 'problem', exc)}. Fix the syntax "
                "(indentation, colons, quotes) and run again."
            ) from None

    def save(self, data: None) -> None:
        raise CampaignError(f"{self._filepath} is a raw campaign file and is never written")

    def _exists(self) -> bool:
        return Path(self._filepath).is_file()

    def _describe(self) -> dict[str, Any]:
        return {"filepath": str(self._filepath), "required": self._required}

    def preview(self) -> JSONPreview:
        """The document as JSON text (kedro-viz)."""
        return JSONPreview(json.dumps(self.load(), default=str))


class DefaultedJSONDataset(JSONDataset):
    """A versioned JSON result that a partial run may read before any run has written it
    (``kedro run --namespaces=rlc_constant_speed.low`` leaves out the un-namespaced node that
    writes it): without a version on disk, ``default`` is returned instead of an error. Its
    consumers treat the default as "not available" and say so in their notes.

    Args:
        default: the value without a version on disk (a JSON-ready dict).
        **kwargs: those of ``kedro_datasets.json.JSONDataset`` (filepath, versioned, ...).
    """

    def __init__(self, *, default: dict[str, Any] | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._default = dict(default or {})

    def load(self) -> Any:
        if not self._exists():
            return dict(self._default)
        return super().load()
