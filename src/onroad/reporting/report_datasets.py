"""A read-only catalog dataset that tolerates absence: the report's window on results that a
run may not have made (sweeps are not part of the default run).

``OptionalDataset`` wraps any Kedro dataset configuration (``versioned: true`` included: it
loads the newest version) and loads ``None`` when the wrapped dataset has no data yet, instead
of failing the run. A dataset that exists but cannot be read still raises (absence is expected,
corruption is not)::

    "reporting.sweeps.{sweep}.anova":
      type: onroad.reporting.report_datasets.OptionalDataset
      dataset:
        type: pandas.CSVDataset
        filepath: data/08_reporting/sweeps/{sweep}_anova.csv
        versioned: true
"""

from __future__ import annotations

from copy import deepcopy
from typing import Any

from kedro.io import AbstractDataset, DatasetError


class OptionalDatasetError(DatasetError):
    """The wrapped dataset configuration is invalid, or the dataset is written to."""


class OptionalDataset(AbstractDataset[None, Any]):
    """Loads the wrapped dataset, or ``None`` when it does not exist (read-only).

    Args:
        dataset: the wrapped dataset's configuration (``type`` and its arguments) or a type name.
        metadata: kedro-viz metadata (layer).
    """

    def __init__(self, dataset: dict[str, Any] | str, metadata: dict[str, Any] | None = None) -> None:
        config = {"type": dataset} if isinstance(dataset, str) else deepcopy(dict(dataset))
        if "type" not in config:
            raise OptionalDatasetError(
                "OptionalDataset needs the wrapped dataset's `type` under `dataset:` "
                f"(got keys {sorted(config)}); see conf/base/catalog_reporting.yml"
            )
        self._config = config
        try:
            self._dataset = AbstractDataset.from_config("optional", deepcopy(config))
        except DatasetError as exc:
            raise OptionalDatasetError(f"OptionalDataset: invalid wrapped dataset {config}: {exc}") from exc
        self.metadata = metadata

    def load(self) -> Any:
        if not self._dataset.exists():
            return None
        return self._dataset.load()

    def save(self, data: Any) -> None:
        raise OptionalDatasetError(
            f"OptionalDataset({self._config.get('type')}) is read-only; the pipeline that makes "
            "this result saves it through its own catalog entry"
        )

    def _exists(self) -> bool:
        return bool(self._dataset.exists())

    def _describe(self) -> dict[str, Any]:
        return {"dataset": self._config}
