"""Access to the project's parameters while pipelines are *built*.

Modular-pipeline namespaces (one per suspension level, gear, drive mode, ...) are declared in
``conf/base/parameters_*.yml``, so ``create_pipeline()`` has to know the parameters before any
node runs. Kedro 1.x does not hand the config loader to ``register_pipelines``; the
``after_context_created`` hook in :mod:`onroad.hooks` records it here (so ``--env`` and
``--params`` are honoured), and outside a session (unit tests, scripts) the base + local
configuration of the project folder is loaded instead.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

_loader_holder: dict[str, Any] = {}

PROJECT_ROOT = Path(__file__).resolve().parents[2]


def remember_config_loader(config_loader: Any) -> None:
    """Keep the running session's config loader (called by the hook)."""
    _loader_holder.clear()
    _loader_holder["loader"] = config_loader


def forget_config_loader() -> None:
    """Drop the recorded config loader (tests that run a temporary project call this after)."""
    _loader_holder.clear()


def project_parameters() -> dict[str, Any]:
    """The merged parameters (base, run env, runtime ``--params``) as a plain dict."""
    cached = _loader_holder.get("parameters")
    if cached is not None:  # resolving every parameters file costs ~1 s: once per loader
        return copy.deepcopy(cached)
    loader = _loader_holder.get("loader")
    if loader is None:
        from kedro.config import OmegaConfigLoader

        loader = OmegaConfigLoader(
            conf_source=str(PROJECT_ROOT / "conf"), base_env="base", default_run_env="local"
        )
        _loader_holder["loader"] = loader
    try:
        params = dict(loader["parameters"])
    except KeyError:
        params = {}
    _loader_holder["parameters"] = params
    return copy.deepcopy(params)


def cases(section: str, default: list[str] | None = None) -> list[str]:
    """Names of the cases declared under ``section`` in the parameters.

    A *case* is a key of ``parameters[section]`` whose value is a mapping and does not start
    with ``_`` (keys starting with ``_`` hold shared defaults or YAML anchors). Each case becomes
    one modular-pipeline namespace ``<section>.<case>``.
    """
    params = project_parameters().get(section) or {}
    names = [k for k, v in params.items() if isinstance(v, dict) and not str(k).startswith("_")]
    return names or list(default or [])
