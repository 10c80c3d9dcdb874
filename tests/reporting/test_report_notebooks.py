"""The notebooks run top to bottom (nbclient, the venv's ``python3`` kernel) on the sample
campaign, load the project through ``%load_ext kedro.ipython`` and produce their figures."""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"

pytestmark = pytest.mark.slow


def _kernel_python() -> str:
    """The interpreter behind the ``python3`` kernel nbclient starts (must be this venv's)."""
    from jupyter_client.kernelspec import KernelSpecManager

    spec = KernelSpecManager().get_kernel_spec("python3")
    return spec.argv[0]


def run_notebook(name: str, timeout_s: int = 600) -> nbformat.NotebookNode:
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    client = NotebookClient(nb, timeout=timeout_s, kernel_name="python3",
                            resources={"metadata": {"path": str(NOTEBOOKS)}})
    client.execute()
    return nb


def _outputs(nb, kind: str) -> list:
    return [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.get("output_type") == kind]


def test_kernel_is_the_project_venv():
    exe = _kernel_python()
    assert exe in ("python", "python3", sys.executable) or Path(exe).resolve() == Path(sys.executable).resolve()


def test_drive_to_road_load_notebook(ingested_catalog):
    nb = run_notebook("01_drive_to_road_load.ipynb")
    assert not _outputs(nb, "error")
    text = "".join(o.get("text", "") for o in _outputs(nb, "stream"))
    assert "data frames" in text and "samples at 10.0 Hz" in text
    assert "F(v) = " in text and "RMSE vs reference" in text
    first = nb.cells[1]
    assert first.source.strip() == "%load_ext kedro.ipython"
    figures = [o for o in _outputs(nb, "display_data") + _outputs(nb, "execute_result")
               if "application/vnd.plotly.v1+json" in o.get("data", {})]
    assert len(figures) >= 3


def test_sweep_results_notebook(ingested_catalog):
    nb = run_notebook("02_sweep_results.ipynb")
    assert not _outputs(nb, "error")
    text = "".join(o.get("text", "") for o in _outputs(nb, "stream"))
    assert "configurations" in text
    assert "rlc_coastdown:" in text  # the selected parameter set, ready for conf/local
