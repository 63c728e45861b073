"""The main job, ``python train.py`` (``phase=all``): vision -> where -> rl -> the whole network in the loop.

Every phase runs as it would alone, each into its own sub-folder of the job's run folder (``vision/``,
``where/``, ``rl/``: each a complete run with its resolved config, TensorBoard events, checkpoints and
figures); the where phase starts from this job's vision checkpoint. Then ``loop/`` holds a closed-loop
evaluation in the simulator: camera -> eye -> motor units on the rl phase's evaluation starts, beside
the paper's shortcut on the same starts (the rl phase's own evaluation). ``summary.json`` gathers the
figures of all of it. ``python train.py resume=<job folder>`` continues an interrupted job in place.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from dockbot.checkpoint import LAST
from dockbot.config import whole_number
from dockbot.errors import DockbotError
from dockbot.phases.common import prepare_run_dir

PHASE = "all"
PHASES: tuple[str, ...] = ("vision", "where", "rl")
SUMMARY = "summary.json"
# The paper's figures as the phases write them, relative to the job folder.
FIGURES: dict[str, str] = {
    "fig4a_receptive_fields": "vision/receptive_fields.png",
    "fig4bc_lateral_fields": "where/where_fields.png",
    "fig5_relaxation": "where/relaxation.png",
    "fig6_weights": "rl/weights.png",
}


def is_job_folder(path: str | Path) -> bool:
    """Whether ``path`` is the run folder of a main job (its resolved config names phase ``all``)."""
    config = Path(path) / "resolved_config.yaml"
    if not config.is_file():
        return False
    return OmegaConf.load(config).get("phase", {}).get("name") == PHASE


def phase_config(cfg: DictConfig, name: str, **overrides: Any) -> DictConfig:
    """The config of one phase of the job: the job's config with ``phase`` set to that phase's settings."""
    if name not in cfg.phase:
        raise DockbotError(f"phase=all has no settings for phase {name!r} (conf/phase/all.yaml)")
    sub = OmegaConf.to_container(cfg, resolve=True)
    sub["phase"] = sub["phase"][name]
    sub.update(resume=None, **overrides)
    return OmegaConf.create(sub)


def train_all(cfg: DictConfig, run_dir: str | Path) -> dict[str, Any]:
    """Run the phases and the closed loop into ``run_dir`` (or continue the job ``cfg.resume``); the summary."""
    run_dir = Path(run_dir)
    if cfg.get("resume"):
        run_dir = Path(cfg.resume)
        cfg = OmegaConf.load(run_dir / "resolved_config.yaml")
        print(f"continuing the main job in {run_dir} with its config (other overrides are ignored)")
    else:
        prepare_run_dir(cfg, run_dir)
    seconds: dict[str, float] = {}
    results: dict[str, Any] = {}
    started = time.perf_counter()
    for name in PHASES:
        phase_started = time.perf_counter()
        results[name] = _run_phase(cfg, run_dir, name)
        seconds[name] = round(time.perf_counter() - phase_started, 1)
    loop_started = time.perf_counter()
    loop = _closed_loop(cfg, run_dir)
    seconds["loop"] = round(time.perf_counter() - loop_started, 1)
    seconds["total"] = round(time.perf_counter() - started, 1)
    summary = _summary(run_dir, results, loop, seconds)
    (run_dir / SUMMARY).write_text(json.dumps(summary, indent=2) + "\n")
    print(f"main job: {json.dumps({k: summary[k] for k in ('oracle_success', 'vision_success', 'seconds')})}")
    return summary


def _run_phase(cfg: DictConfig, run_dir: Path, name: str) -> dict[str, Any]:
    """One phase into ``run_dir/name``: skipped when already done, resumed when interrupted, else trained."""
    from dockbot.phases.rl import train_rl
    from dockbot.phases.vision import train_vision
    from dockbot.phases.where import train_where

    folder = run_dir / name
    done = folder / "eval.json"
    if done.is_file():
        print(f"main job: phase {name} already done in {folder}")
        return json.loads(done.read_text())
    last = folder / "checkpoints" / LAST
    overrides: dict[str, Any] = {}
    if name == "where":
        overrides["vision_checkpoint"] = str(run_dir / "vision" / "checkpoints" / LAST)
    sub = phase_config(cfg, name, **overrides)
    if last.is_file():
        sub.resume = str(last)
    train = {"vision": train_vision, "where": train_where, "rl": train_rl}[name]
    print(f"main job: phase {name} into {folder}")
    try:
        return train(sub, folder)
    except SystemExit as stop:
        if stop.code == 130:  # Ctrl-C: the phase kept its checkpoint; the job can go on from there
            print(f"main job interrupted in phase {name}; continue all of it with: python train.py resume={run_dir}")
        raise


def _closed_loop(cfg: DictConfig, run_dir: Path) -> dict[str, Any]:
    """The trained eye and motor units in the simulator on the rl evaluation's starts (``loop/``)."""
    from dockbot.robots.sim import deploy_sim

    loop = cfg.phase.loop
    videos = whole_number(loop, "videos", 0)
    deploy_cfg = OmegaConf.create({
        "checkpoint": str(run_dir / "rl" / "checkpoints" / LAST),
        "eye": str(run_dir / "where" / "checkpoints" / LAST),
        "perception": "vision",
        "episodes": whole_number(loop, "episodes", 1),
        "seed": whole_number(loop, "seed", 0),
        "starts": None,
        "greedy": True,
        "video": videos > 0,
        "video_episodes": videos,
        **{key: loop[key] for key in loop if key not in ("episodes", "seed", "videos")},
    })  # fmt: skip
    folder = run_dir / "loop"
    folder.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(deploy_cfg, folder / "resolved_config.yaml")
    return deploy_sim(deploy_cfg, folder)


def _summary(run_dir: Path, results: dict[str, Any], loop: dict[str, Any], seconds: dict[str, float]) -> dict:
    """The job's summary: each phase's evaluation, the loop beside the shortcut, timings, figure files."""
    figures = {key: path for key, path in FIGURES.items() if (run_dir / path).is_file()}
    figures["fig7_top_views"] = sorted(str(p.relative_to(run_dir)) for p in run_dir.glob("rl/top_view_*.png"))
    figures["loop_top_views"] = sorted(str(p.relative_to(run_dir)) for p in run_dir.glob("loop/top_view_*.png"))
    figures["movies"] = sorted(str(p.relative_to(run_dir)) for p in run_dir.glob("loop/movies/*.mp4"))
    oracle, vision = results["rl"]["success_rate"], loop["success_rate"]
    return {
        "oracle_success": oracle,
        "vision_success": vision,
        "vision_minus_oracle_points": round(100 * (vision - oracle), 2),
        "phases": results,
        "loop": json.loads((run_dir / "loop" / SUMMARY).read_text()),
        "seconds": seconds,
        "figures": figures,
        "checkpoints": {name: f"{name}/checkpoints/{LAST}" for name in PHASES},
    }
