"""Find an algorithm's chain and loss by name (the sweep's ``algorithm`` / ``chain`` keys).

Every algorithm module (``onroad.pipelines.<algorithm>.nodes``) exposes ``CHAIN`` (an
:class:`onroad.stages.Chain`) and ``sweep_loss(model, campaign_reference, loss_params) -> float``
and may expose ``sweep_diagnostics(model) -> {name: float}``. A sweep can name another module
with ``chain: "package.module:ATTRIBUTE"`` (the loss is then looked up in the same module).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from onroad.stages import Chain

from .grid import SweepConfigError


@dataclass(frozen=True)
class Algorithm:
    """A sweepable algorithm: its chain, loss and optional diagnostics."""

    module: str
    chain: Chain
    loss: Callable[..., Any]
    diagnostics: Callable[[Any], Mapping[str, float]] | None = None

    @property
    def extras(self) -> list[str]:
        """Static inputs its stages read, in first-use order (dataset names)."""
        seen: list[str] = []
        for stage in self.chain.stages:
            for e in stage.extras:
                if e not in seen:
                    seen.append(e)
        return seen


def resolve_algorithm(algorithm: str, chain_ref: str | None = None) -> Algorithm:
    """Import ``CHAIN`` and ``sweep_loss`` of ``algorithm`` (or of ``chain_ref``).

    Raises:
        SweepConfigError: the module, chain or loss does not exist, naming what to provide.
    """
    module_name, _, attr = (chain_ref or f"onroad.pipelines.{algorithm}.nodes:CHAIN").partition(":")
    attr = attr or "CHAIN"
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise SweepConfigError(f"sweep algorithm {algorithm!r}: cannot import {module_name} ({exc})") from exc
    chain = getattr(module, attr, None)
    if not isinstance(chain, Chain):
        raise SweepConfigError(
            f"sweep algorithm {algorithm!r}: {module_name}.{attr} is not an onroad.stages.Chain "
            "(each algorithm's nodes.py must define CHAIN)"
        )
    loss = getattr(module, "sweep_loss", None)
    if not callable(loss):
        raise SweepConfigError(
            f"sweep algorithm {algorithm!r}: {module_name} has no sweep_loss(model, "
            "campaign_reference, loss_params) function"
        )
    diag = getattr(module, "sweep_diagnostics", None)
    return Algorithm(module_name, chain, loss, diag if callable(diag) else None)
