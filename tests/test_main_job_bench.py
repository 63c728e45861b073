"""bench/main_job.py: the main job's figures read from its folder and judged against the targets."""

import json
from pathlib import Path

import pytest
from conftest import load_script


def load_bench():
    return load_script("bench/main_job.py", "bench_main_job")


def finished_job(folder: Path, total: float, vision: float, worst_points: float) -> Path:
    """A main job's folder holding just what the bench reads (the keys train.py writes)."""
    (folder / "vision").mkdir(parents=True)
    seconds = {"vision": vision, "where": 50.0, "rl": 17.0, "loop": 22.0, "total": total}
    scenes = {"flower_contrast0.5": 0.983, "flower_contrast1": 0.982}
    loop = {scene: {"success_rate": share, "outcomes": {"docked": round(1000 * share), "hit": 1}}
            for scene, share in scenes.items()}  # fmt: skip
    summary = {"seconds": seconds, "scenes": scenes, "loop": loop, "oracle_success": 0.999,
               "worst_minus_oracle_points": worst_points}  # fmt: skip
    (folder / "summary.json").write_text(json.dumps(summary))
    figures = {"train_seconds": vision - 6.0, "reconstruction_error": 0.5912, "fields": {"localised": 0.484}}
    (folder / "vision" / "eval.json").write_text(json.dumps(figures))
    return folder


@pytest.mark.parametrize(
    ("total", "vision", "worst_points", "met"),
    [
        (148.7, 86.8, -1.7, (True, True, True)),
        (180.0, 90.0, -3.0, (True, True, True)),  # a bound itself meets its target
        (180.1, 86.8, -1.7, (False, True, True)),
        (165.1, 90.5, -1.7, (True, False, True)),  # the phase, though its training took 84.5 s
        (165.1, 86.8, -3.5, (True, True, False)),
    ],
)
def test_each_target_is_judged_on_its_own_figure(tmp_path, total, vision, worst_points, met):
    bench = load_bench()
    figures = bench.job_figures(finished_job(tmp_path / "job", total, vision, worst_points))
    assert figures["total_seconds"] == total and figures["vision_seconds"] == vision
    assert figures["vision_train_seconds"] == vision - 6.0 and figures["loop_seconds"] == 22.0
    assert figures["localised"] == 0.484 and figures["loop"]["flower_contrast1"]["outcomes"]["docked"] == 982
    assert tuple(bench.verdicts(figures).values()) == met


def test_a_folder_that_is_no_finished_job_is_one_clear_error(tmp_path):
    bench = load_bench()
    with pytest.raises(SystemExit, match="is not a finished main job"):
        bench.job_figures(tmp_path)
