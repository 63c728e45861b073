"""The command lines before Hydra starts: a run folder that cannot be made, and a main job resumed in place."""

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
    (tmp_path / "checkpoints").mkdir()
    (tmp_path / "checkpoints" / "last.pt").write_bytes(b"")
    assert resolved("rl") == str(tmp_path / "checkpoints" / "last.pt")
    (tmp_path / "resolved_config.yaml").write_text("phase:\n  name: all\n")
    assert resolved("all") == str(tmp_path)
    cfg = OmegaConf.create({"resume": "elsewhere.pt", "phase": {"name": "rl"}})
    tasks.resume_own_folder(cfg)
    assert cfg.resume == "elsewhere.pt"  # only auto is resolved
