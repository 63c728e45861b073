"""The main job, ``python train.py``: every phase, the closed loop, the summary, resuming in place."""

import json
import shutil
import signal

import pytest
import torch
from conftest import ALL_TINY, WHERE_TINY, compose_train, interrupt_at_call, run_entry, tensorboard_tags, train_options
from omegaconf import OmegaConf

from dockbot.checkpoint import load_checkpoint
from dockbot.main_job import FIGURES, train_all
from dockbot.phases.options import TrainOptions


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("job")
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # as train.py sets it: with two cores, rl trains in its own process (rl_beside)
    try:
        train_all(train_options(tiny=ALL_TINY), run_dir)
    finally:
        torch.set_num_threads(threads)
    return run_dir


def test_the_job_runs_every_phase_and_the_loop(job):
    summary = json.loads((job / "summary.json").read_text())
    assert set(summary["phases"]) == {"vision", "where", "rl"}
    assert summary["oracle_success"] == summary["phases"]["rl"]["success_rate"]
    # the held-out test photo as table and floor, at two contrasts, and with distractors around the target
    scenes = ["flower_contrast0.5", "flower_contrast1", "flower_contrast1_distractors8"]
    assert list(summary["loop"]) == list(summary["scenes"]) == scenes
    rates = [summary["loop"][scene]["success_rate"] for scene in scenes]
    assert summary["vision_success"] == round(sum(rates) / 3, 4) and summary["vision_success_worst"] == min(rates)
    for scene, contrast, distractors in zip(scenes, (0.5, 1.0, 1.0), (0, 0, 8), strict=True):
        loop = summary["loop"][scene]
        assert loop["perception"] == "vision" and loop["episodes"] == 20  # the rl eval's starts
        assert loop["calibration"]  # a fit (in the validation photo's scene), or the reason it was skipped
        assert loop["scene"]["table_photo"].endswith("flower.jpg") and loop["scene"]["texture_contrast"] == contrast
        assert loop["scene"]["distractors"] == distractors
        assert loop["track_steps"] == 5
    assert set(summary["seconds"]) == {"vision", "where", "rl", "loop", "total"}
    for name in ("vision", "where", "rl"):
        assert load_checkpoint(job / summary["checkpoints"][name], name)["phase"] == name
        tags = tensorboard_tags(job / name)
        assert tags["scalars"], f"{name} logged no scalars"
    for key in FIGURES:
        assert (job / summary["figures"][key]).is_file(), key
    assert summary["figures"]["fig7_top_views"] == ["rl/top_view_0.png"]
    assert summary["figures"]["movies"] == ["loop/flower_contrast0.5/movies/episode_0000.mp4"]  # the first scene


def test_the_scenes_run_at_once_give_the_figures_of_one_after_the_other(job, tmp_path):
    from dockbot.main_job import _closed_loop

    copy = tmp_path / "job"
    shutil.copytree(job, copy, ignore=shutil.ignore_patterns("loop"))
    cfg = OmegaConf.load(copy / "resolved_config.yaml")
    cfg.phase.loop.parallel = False
    scenes = list(_closed_loop(TrainOptions.from_config(cfg), copy))
    summary = json.loads((job / "summary.json").read_text())  # the job ran its scenes two at once (two cores)
    assert scenes == list(summary["loop"])
    for scene in scenes:
        serial = json.loads((copy / "loop" / scene / "summary.json").read_text())
        for key in ("success_rate", "outcomes", "mean_steps_docked", "blind_steps", "calibration"):
            assert serial[key] == summary["loop"][scene][key], (scene, key)


def test_the_where_phase_starts_from_the_job_s_vision(job):
    where = load_checkpoint(job / "where", "where")
    assert where["state"]["vision"]["path"] == str(job / "vision" / "checkpoints" / "last.pt")


def test_a_later_phase_run_alone_picks_up_the_job_s_checkpoints(job, tmp_path):
    from dockbot.phases.where import train_where

    train_where(train_options(f"runs_root={job}", "where.training.steps=50", tiny=WHERE_TINY), tmp_path)
    assert load_checkpoint(tmp_path, "where")["state"]["vision"]["path"] == str(job / "vision/checkpoints/last.pt")


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_job_continues_in_place(tmp_path, monkeypatch, capsys, sig, status):
    from dockbot.networks.associator import Associator

    interrupt_at_call(monkeypatch, Associator, "learn", 50, sig)
    with pytest.raises(SystemExit) as stopped:
        train_all(train_options(tiny=ALL_TINY), tmp_path)
    assert stopped.value.code == status
    said = capsys.readouterr().err
    assert said.count("continue with: ") == 1 and f"continue with: python train.py resume={tmp_path}\n" in said
    monkeypatch.undo()
    assert (tmp_path / "vision" / "eval.json").is_file() and not (tmp_path / "where" / "eval.json").exists()
    assert load_checkpoint(tmp_path / "where", "where")["state"]["counters"]["steps"] == 60 + 50  # the hierarchy's
    kept = json.loads((tmp_path / "seconds.json").read_text())
    summary = train_all(train_options("seed=5", f"resume={tmp_path}", tiny=ALL_TINY), tmp_path / "ignored")
    assert summary["phases"]["where"]["steps"] == 60 + 200 and (tmp_path / "summary.json").is_file()
    assert summary["seconds"]["vision"] == kept["vision"] > 0  # the time vision took, not that of skipping it
    assert summary["seconds"]["total"] > kept["elapsed"]
    assert not (tmp_path / "ignored").exists()  # the job went on in its own folder, with its own config


@pytest.mark.slow
def test_python_train_py_runs_the_main_job(tmp_path):
    result = run_entry("train.py", *ALL_TINY, f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    assert "main job:" in result.stdout
    assert {"vision", "where", "rl", "loop", "summary.json"} <= {p.name for p in tmp_path.iterdir()}


@pytest.mark.slow
def test_a_phase_that_fails_beside_the_others_fails_the_job(tmp_path, monkeypatch):
    from dockbot.errors import TrainingDiverged

    monkeypatch.setattr(torch, "get_num_threads", lambda: 1)  # as train.py sets it: rl in its own process
    diverging = train_options("rl.learner.critic_rate=1e6", "rl.learner.motor_rate=1e6", tiny=ALL_TINY)
    with pytest.raises(TrainingDiverged, match="phase rl of the main job diverged in its own process"):
        train_all(diverging, tmp_path)
    assert (tmp_path / "where" / "eval.json").is_file()  # the phases beside it went on
    assert not (tmp_path / "rl" / "eval.json").exists() and not (tmp_path / "summary.json").exists()


@pytest.mark.parametrize(("name", "text", "said"), [
    ("resolved_config.yaml", "phase: [unclosed", "resolved_config.yaml is corrupt"),
    ("vision/eval.json", "{not json", "eval.json is corrupt"),
])  # fmt: skip
def test_continuing_a_job_whose_files_are_corrupt_is_one_clear_error(tmp_path, name, text, said):
    from dockbot.errors import DockbotError

    (tmp_path / "vision").mkdir()
    OmegaConf.save(compose_train(tiny=ALL_TINY), tmp_path / "resolved_config.yaml")
    (tmp_path / name).write_text(text)
    with pytest.raises(DockbotError, match=said):
        train_all(train_options(f"resume={tmp_path}", tiny=ALL_TINY), tmp_path)
