"""The command lines before Hydra starts: a run folder that cannot be made, and a main job resumed in place."""

import pytest
from conftest import run_entry
from omegaconf import OmegaConf

from dockbot.cli import folder_problem, resume_in_place


def test_a_run_folder_that_cannot_be_made_is_found(tmp_path):
    assert folder_problem(str(tmp_path / "new" / "${now:%Y-%m-%d}")) is None
    (tmp_path / "file").write_text("")
    assert folder_problem(str(tmp_path / "file" / "run")) == f"{tmp_path / 'file'} is not a folder"
    assert folder_problem("/proc/no/such/run").startswith("nothing can be created in /proc")
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".dockbot-check-")]  # the trial folder is gone


def test_an_unmakeable_run_folder_is_one_clear_error(tmp_path):
    (tmp_path / "file").write_text("")
    for script in ("train.py", "deploy.py"):
        result = run_entry(script, f"hydra.run.dir={tmp_path / 'file' / 'run'}")
        assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
        assert f"the run folder {tmp_path / 'file' / 'run'} cannot be created: " in result.stderr
        assert "is not a folder; choose another with hydra.run.dir=" in result.stderr


def test_a_main_job_resumed_runs_in_its_own_folder(tmp_path):
    job = tmp_path / "job"
    job.mkdir()
    OmegaConf.save(OmegaConf.create({"phase": {"name": "all"}}), job / "resolved_config.yaml")
    assert resume_in_place([f"resume={job}"]) == [f"resume={job}", f"hydra.run.dir='{job}'", "hydra.output_subdir=null"]
    mine = [f"resume={job}", "hydra.run.dir=elsewhere"]
    assert resume_in_place(mine) == mine  # a folder the user chose stays theirs
    checkpoint = [f"resume={job / 'rl' / 'checkpoints' / 'last.pt'}"]
    assert resume_in_place(checkpoint) == checkpoint  # a phase resumed from a checkpoint is a new run


def test_resume_auto_finds_what_an_earlier_start_left_in_the_run_folder(tmp_path, monkeypatch):
    """A requeued job's resume=auto: its main job folder, its phase's last.pt, or nothing (start afresh)."""
    from dockbot import tasks

    monkeypatch.setattr(tasks, "run_dir", lambda: tmp_path)

    def resolved(phase: str) -> str | None:
        cfg = OmegaConf.create({"resume": "auto", "phase": {"name": phase}})
        tasks.resume_own_folder(cfg)
        return cfg.resume

    assert resolved("rl") is None and resolved("all") is None  # a fresh folder (Hydra's .hydra/ only)
    from dockbot.checkpoint import save_checkpoint
    from dockbot.errors import DockbotError

    save_checkpoint(tmp_path / "checkpoints" / "last.pt", "rl", {}, {})
    assert resolved("rl") == str(tmp_path / "checkpoints" / "last.pt")
    with pytest.raises(DockbotError, match="is a phase rl checkpoint, and this run is phase vision"):
        resolved("vision")  # another phase's run in this folder: not continued as if it were this one
    (tmp_path / "resolved_config.yaml").write_text("phase:\n  name: all\n")
    assert resolved("all") == str(tmp_path)
    cfg = OmegaConf.create({"resume": "elsewhere.pt", "phase": {"name": "rl"}})
    tasks.resume_own_folder(cfg)
    assert cfg.resume == "elsewhere.pt"  # only auto is resolved


@pytest.mark.parametrize(
    ("argv", "said"),
    [
        (["epsiodes=5"], "error: deploy has no option epsiodes (misspelt? --cfg job lists the options)"),
        (["robot=foo"], "error: robot=foo is not a preset; choose one of ros2, sim, video"),
        (["+foo=1"], "error: deploy has no option foo: +foo=1 would add one that nothing reads"),
        (["episodes=[1"], "error: cannot read the command line's overrides: no viable alternative at input '[1'"),
    ],
)
def test_overrides_that_do_not_compose_are_one_line_and_exit_2(argv, said, capsys):
    from dockbot.overrides import check_overrides

    with pytest.raises(SystemExit) as refused:
        check_overrides("deploy", argv)
    assert refused.value.code == 2 and capsys.readouterr().err.strip() == said


def test_good_overrides_and_hydra_flags_pass(capsys):
    from dockbot.overrides import check_overrides

    check_overrides("deploy", ["robot=video", "robot.fps=3", "hydra.run.dir=/tmp/x", "++episodes=4"])
    check_overrides("train", ["phase=rl", "rl=lean", "phase.eval.episodes=3"])
    check_overrides("deploy", ["-m", "seed=1,2"])  # a sweep's syntax is Hydra's to read
    assert capsys.readouterr().err == ""


@pytest.mark.slow
def test_a_misspelt_key_on_the_command_line_is_one_line():
    result = run_entry("deploy.py", "epsiodes=5")
    assert result.returncode == 2 and result.stderr.strip() == (
        "error: deploy has no option epsiodes (misspelt? --cfg job lists the options)"
    )


@pytest.mark.slow
def test_one_run_per_folder(tiny_run, tmp_path):
    """A second run into a folder that holds a run is refused; a run that wrote nothing leaves it free."""
    folder = f"hydra.run.dir={tmp_path / 'run'}"
    failed = run_entry("deploy.py", "checkpoint=/nothing/here", "episodes=2", folder)
    assert failed.returncode == 2 and "checkpoint not found" in failed.stderr
    first = run_entry("deploy.py", f"checkpoint={tiny_run}", "episodes=2", "top_views=0", folder)
    assert first.returncode == 0, first.stderr
    second = run_entry("deploy.py", f"checkpoint={tiny_run}", "episodes=3", "top_views=0", folder)
    assert second.returncode == 2 and second.stderr.strip() == (
        f"error: {tmp_path / 'run'} already holds a run; give this one its own folder (hydra.run.dir=...), or "
        "continue that one with resume=..."
    )
    assert '"episodes": 2' in (tmp_path / "run" / "summary.json").read_text()  # the first run's, untouched
