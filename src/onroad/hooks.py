"""Project hooks: keep the config loader for pipeline construction; summarise a run."""

from __future__ import annotations

from typing import Any

from kedro.framework.hooks import hook_impl

from onroad.project_config import remember_config_loader


class ProjectConfigHook:
    """Record the session's config loader so ``create_pipeline`` can read declared cases."""

    @hook_impl
    def after_context_created(self, context: Any) -> None:
        remember_config_loader(context.config_loader)


class RunSummaryHook:
    """Print a short rich summary of the headline results at the end of ``kedro run``."""

    @hook_impl
    def after_pipeline_run(self, run_params: dict[str, Any], pipeline: Any, catalog: Any) -> None:
        try:
            from onroad.reporting.summary import print_run_summary
        except ImportError:  # reporting not installed in this build
            return
        print_run_summary(catalog, pipeline)
