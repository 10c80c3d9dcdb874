"""Kedro project settings."""

from kedro.config import OmegaConfigLoader

from onroad.hooks import ProjectConfigHook, RunSummaryHook

HOOKS = (ProjectConfigHook(), RunSummaryHook())

CONFIG_LOADER_CLASS = OmegaConfigLoader
CONFIG_LOADER_ARGS = {
    "base_env": "base",
    "default_run_env": "local",
}
