"""Accuracy as a matrix: seeds x vehicle families through the default ``kedro run``.

For every (family, seed) the sample generator writes a campaign and its truth, a temporary copy
of this project runs ``kedro run --params raw_dir=<campaign>`` exactly as a user would (a real
process, the default pipeline, no other option), and the results are scored against the truth
(:mod:`onroad.sample.scoring`). The table has one column per run and one row per figure (the
worst case of each figure's cases in the run), then the worst over the runs with where it
occurred. The cycle-energy figure is followed by its two sources (:mod:`truth_cycles`): the
estimators' own error (the same comparison with the true road load as the reference) and the
laboratory reference's deviation from the truth. The last line reads
``worst <figure>=<value> ...`` so scripts can parse it.

    .venv/bin/python benchmarks/accuracy.py                      # 3 seeds x 2 families
    .venv/bin/python benchmarks/accuracy.py --seeds 0 1 2 3 --families taycan_2gear
    .venv/bin/python benchmarks/accuracy.py --reuse              # keep generated campaigns

Campaigns off the matrix (another seed, a variant of :mod:`onroad.sample.variants`, files
deleted after generation, as a user's campaign arrives with something missing) are given as
``--run FAMILY:SEED[:VARIANT[:GLOB,GLOB...]]`` (repeatable, with ``--scale``), for example::

    .venv/bin/python benchmarks/accuracy.py --scale 0.5 \
        --run "taycan_2gear:31:winter_day:imu/drive_002.csv" \
        --run "compact_bev_1gear:17:no_steering:can/drive_003.*"

Takes ~1 min per run on 2 cores. Run by hand (not a test); the CI tests run one seed per family.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

PROJECT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(PROJECT / "src"))

from onroad.sample import generate_campaign, load_truth  # noqa: E402
from onroad.sample.scoring import score_run  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from truth_cycles import truth_cycle_scores  # noqa: E402

FIGURES = (
    ("coastdown_rmse_n", "coastdown RMSE per case, N (worst case)"),
    ("constant_speed_rmse_n", "constant-speed RMSE per level, N (worst case)"),
    ("map_mae_pct_points.motoring", "motoring map MAE, pp (worst gear)"),
    ("map_mae_pct_points.regen", "regenerative map MAE, pp (worst gear)"),
    ("cycle_energy_mean_abs_diff_pct", "cycle energy, estimated vs reference, mean |diff| %"),
    ("cycle_energy_vs_true_road_load_pct",
     "  of which the estimators: estimated vs reference with the true road load, %"),
    ("cycle_energy_lab_vs_true_pct", "  of which the lab: lab vs true road load, reference sets, %"),
    ("replay_mean_abs_error_pct", "replay vs measured battery energy, mean |error| %"),
    ("upshift_mean_deviation_kmh", "upshift line, mean deviation km/h (worst mode)"),
    ("imu_offset_error_ms", "IMU clock offset error, ms (worst drive)"),
)


def worst_of(scores: dict, figure: str) -> tuple[float, str]:
    """The largest value of ``figure`` over its cases in one run, and the case."""
    if "." in figure and figure.startswith("map_mae"):
        prefix, direction = figure.split(".")
        items = {k.split(".", 1)[1]: v for k, v in scores.items()
                 if k.startswith(prefix + ".") and k.endswith("_" + direction)}
    else:
        items = {k.split(".", 1)[1] if "." in k else "": v for k, v in scores.items()
                 if k == figure or k.startswith(figure + ".")}
    items = {k: v for k, v in items.items()
             if isinstance(v, float) and math.isfinite(v) and k != "all_levels"}
    if not items:
        return math.nan, ""
    case = max(items, key=items.get)
    return items[case], case


def temp_project(root: Path) -> Path:
    """A copy of the project's conf and pyproject with the shipped raw data linked."""
    proj = root / "project"
    if proj.exists():
        shutil.rmtree(proj)
    (proj / "data" / "01_raw").mkdir(parents=True)
    (proj / "src").mkdir()  # Kedro checks the source folder; the package is the installed one
    shutil.copy(PROJECT / "pyproject.toml", proj / "pyproject.toml")
    shutil.copytree(PROJECT / "conf", proj / "conf", ignore=shutil.ignore_patterns("local"))
    (proj / "conf" / "local").mkdir(exist_ok=True)
    for shipped in ("cycles", "reference"):
        if (PROJECT / "data" / "01_raw" / shipped).exists():
            (proj / "data" / "01_raw" / shipped).symlink_to(PROJECT / "data" / "01_raw" / shipped)
    return proj


def parse_run(spec: str) -> dict:
    """``FAMILY:SEED[:VARIANT[:GLOB,GLOB...]]`` as a dict (``variant`` None when empty or
    ``-``; ``remove`` the globs, relative to the campaign folder)."""
    parts = spec.split(":")
    if len(parts) < 2 or not parts[1].lstrip("-").isdigit():
        raise SystemExit(f"--run {spec!r}: expected FAMILY:SEED[:VARIANT[:GLOB,...]]")
    variant = parts[2] if len(parts) > 2 and parts[2] not in ("", "-") else None
    remove = [g for g in (parts[3].split(",") if len(parts) > 3 else []) if g]
    return {"family": parts[0], "seed": int(parts[1]), "variant": variant, "remove": remove}


def run_name(family: str, seed: int, variant: str | None, remove: list[str]) -> str:
    return f"{family}-seed{seed}" + (f"-{variant}" if variant else "") + ("-damaged" if remove else "")


def run_one(family: str, seed: int, workdir: Path, scale: float, reuse: bool,
            variant: str | None = None, remove: list[str] | None = None) -> dict:
    remove = list(remove or [])
    root = workdir / run_name(family, seed, variant, remove)
    camp, truth_dir = root / "campaign", root / "truth"
    t0 = time.time()
    removed: list[str] = []
    if not (reuse and (camp / "vehicle.yml").exists()):
        generate_campaign(family, camp, truth_dir, seed=seed, scale=scale, progress=False,
                          overwrite=True, variant=variant)
        for pattern in remove:
            for f in sorted(camp.glob(pattern)):
                f.unlink()
                removed.append(str(f.relative_to(camp)))
    proj = temp_project(root)
    env = {**os.environ, "KEDRO_DISABLE_TELEMETRY": "true"}
    kedro = Path(sys.executable).with_name("kedro")
    proc = subprocess.run([str(kedro), "run", "--params", f"raw_dir={camp}"], cwd=proj, env=env,
                          capture_output=True, text=True)
    (root / "kedro_run.log").write_text(proc.stdout + proc.stderr)
    scores = {}
    if proc.returncode == 0:
        truth = load_truth(truth_dir)
        scores = {**score_run(proj / "data", truth), **truth_cycle_scores(proj, camp, truth)}
    return {"family": family, "seed": seed, "variant": variant, "removed": removed,
            "rc": proc.returncode, "wall_s": time.time() - t0, "scores": scores,
            "log": root / "kedro_run.log"}


def run_label(r: dict, sep: str = " ") -> str:
    """``family seed N`` plus the variant and what was deleted, for the table and messages."""
    extra = ([r["variant"]] if r.get("variant") else []) + (
        [f"without {', '.join(r['removed'])}"] if r.get("removed") else [])
    return f"{r['family']}{sep}seed {r['seed']}" + "".join(f"{sep}{e}" for e in extra)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--families", nargs="+", default=["taycan_2gear", "compact_bev_1gear"])
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/onroad-accuracy"))
    ap.add_argument("--reuse", action="store_true", help="reuse generated campaigns")
    ap.add_argument("--run", action="append", default=[], metavar="FAMILY:SEED[:VARIANT[:GLOB,...]]",
                    help="a campaign off the matrix (repeatable; replaces --seeds/--families)")
    args = ap.parse_args(argv)
    specs = ([parse_run(s) for s in args.run] if args.run else
             [{"family": f, "seed": s, "variant": None, "remove": []}
              for f in args.families for s in args.seeds])

    from rich.console import Console
    from rich.table import Table

    from onroad.sample import SampleError

    runs = []
    for spec in specs:
        try:
            r = run_one(spec["family"], spec["seed"], args.workdir, args.scale, args.reuse,
                        spec["variant"], spec["remove"])
        except SampleError as exc:  # e.g. variants that cannot be combined: skip that run
            print(f"{run_label({**spec, 'removed': spec['remove']})}: not generated ({exc})",
                  flush=True)
            continue
        status = "ok" if r["rc"] == 0 else f"FAILED (exit {r['rc']}, see {r['log']})"
        print(f"{run_label(r)}: {status} in {r['wall_s']:.0f} s", flush=True)
        runs.append(r)
    table = Table(title="accuracy matrix (worst case per run; the case in brackets)")
    table.add_column("figure")
    for r in runs:
        table.add_column(run_label(r, "\n"))
    table.add_column("worst")
    worst_line = []
    for figure, label in FIGURES:
        cells, worst = [], (math.nan, "")
        for r in runs:
            value, case = worst_of(r["scores"], figure)
            cells.append("—" if not math.isfinite(value) else
                         f"{value:.2f}" + (f" ({case})" if case else ""))
            if math.isfinite(value) and not (value <= worst[0]):
                worst = (value, run_label(r) + (f" {case}" if case else ""))
        table.add_row(label, *cells, "—" if not math.isfinite(worst[0]) else
                      f"{worst[0]:.2f} ({worst[1]})")
        worst_line.append(f"{figure.replace('.', '_')}={worst[0]:.2f}")
    Console(width=240).print(table)
    failed = [r for r in runs if r["rc"] != 0]
    if failed:
        print("runs that did not complete: " + ", ".join(run_label(r) for r in failed))
    print("worst " + " ".join(worst_line))
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
