"""The real entry points, as a user runs them: outputs, the JSON line, and one clear error for bad input."""

import csv
import json
import signal

import pytest
import torch
from conftest import TINY, run_entry
from omegaconf import OmegaConf

from dockbot.checkpoint import save_checkpoint


def assert_clear_error(result, *needles: str) -> None:
    assert result.returncode != 0
    assert "Traceback" not in result.stderr, result.stderr
    for needle in needles:
        assert needle in result.stderr, result.stderr


@pytest.mark.slow
def test_train_then_deploy(tmp_path):
    train_dir, deploy_dir = tmp_path / "train", tmp_path / "deploy"
    result = run_entry("train.py", "phase=rl", *TINY, f"hydra.run.dir={train_dir}")
    assert result.returncode == 0, result.stderr
    assert (train_dir / ".hydra" / "config.yaml").is_file() and (train_dir / "checkpoints" / "last.pt").is_file()
    result = run_entry("deploy.py", "robot=sim", f"checkpoint={train_dir}", "episodes=5", "top_views=2",
                       f"hydra.run.dir={deploy_dir}")  # fmt: skip
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert summary["episodes"] == 5 and set(summary["outcomes"]) == {
        "docked",
        "hit",
        "lost",
        "timeout",
        "stopped",
        "false_dock",
    }
    rows = list(csv.DictReader((deploy_dir / "episodes.csv").open()))
    assert len(rows) == 5 and {r["outcome"] for r in rows} <= {"docked", "hit", "lost", "timeout"}
    assert sum(r["outcome"] == "docked" for r in rows) == summary["outcomes"]["docked"]
    assert (deploy_dir / "top_view_0.png").is_file() and (deploy_dir / "top_view_1.png").is_file()
    path_rows = list(csv.DictReader((deploy_dir / "paths.csv").open()))
    assert [sum(r["episode"] == str(i) for r in path_rows) for i in range(5)] == [int(r["steps"]) + 1 for r in rows]


def test_deploy_from_starts_file(tiny_run, tmp_path):
    starts = tmp_path / "starts.csv"
    starts.write_text("x,y,phi,note\n5.0,0.0,0.0,a\n10.0,-6.5,0.2,b\n")
    result = run_entry("deploy.py", f"checkpoint={tiny_run}", f"starts={starts}", f"hydra.run.dir={tmp_path / 'd'}")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.strip().splitlines()[-1])["episodes"] == 2
    rows = list(csv.DictReader((tmp_path / "d" / "episodes.csv").open()))
    assert [float(rows[1][c]) for c in ("x", "y", "phi")] == pytest.approx([10.0, -6.5, 0.2])


def test_missing_checkpoint(tmp_path):
    result = run_entry("deploy.py", f"checkpoint={tmp_path / 'none.pt'}", f"hydra.run.dir={tmp_path / 'd'}")
    assert_clear_error(result, "checkpoint not found", "none.pt")


def test_no_rl_run_to_default_to(tmp_path):
    result = run_entry("deploy.py", f"runs_root={tmp_path}", f"hydra.run.dir={tmp_path / 'd'}")
    assert_clear_error(result, "no rl checkpoint found")


def test_corrupt_checkpoint(tmp_path):
    bad = tmp_path / "last.pt"
    bad.write_bytes(b"\x80\x04garbage")
    result = run_entry("deploy.py", f"checkpoint={bad}", f"hydra.run.dir={tmp_path / 'd'}")
    assert_clear_error(result, "corrupt", "last.pt")


def test_checkpoint_of_another_phase(tmp_path):
    other = save_checkpoint(tmp_path / "vision.pt", "vision", {}, {"w": torch.zeros(1)})
    result = run_entry("deploy.py", f"checkpoint={other}", f"hydra.run.dir={tmp_path / 'd'}")
    assert_clear_error(result, "phase 'vision', expected phase 'rl'")


def test_unknown_config_key(tmp_path):
    result = run_entry("train.py", "rl.learner.rate=0.3", f"hydra.run.dir={tmp_path / 'd'}")
    assert_clear_error(result, "rl.learner.rate")


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        ("x,y\n5,0\n", "lacks column(s) ['phi']"),
        ("x,y,phi\n5,13,0\n", "line 2: start x=5.0, y=13.0, phi=0.0 has the target outside the visual field"),
        ("x,y,phi\n5,0,0\n0.5,0,0.5\n", "line 3: start x=0.5, y=0.0, phi=0.5 hits the table"),
        ("x,y,phi\n5,zero,0\n", "must be numbers"),
        ("x,y,phi\n", "has no rows"),
        ("x,y,phi\n6,0,1e39\n", "line 2: x,y,phi must be finite numbers of at most 3.4e+38 in size"),
        ("x,y,phi\n-2,0,0\n", "line 2: start x=-2.0, y=0.0, phi=0.0 lies inside the table (x < 0)"),
    ],
)
def test_bad_starts_file(tiny_run, tmp_path, content, needle):
    starts = tmp_path / "starts.csv"
    starts.write_text(content)
    result = run_entry("deploy.py", f"checkpoint={tiny_run}", f"starts={starts}", f"hydra.run.dir={tmp_path / 'd'}")
    assert_clear_error(result, needle, "starts.csv")


@pytest.mark.parametrize(("sig", "status", "said"), [(signal.SIGINT, 130, "interrupted"),
                                                     (signal.SIGTERM, 143, "stopped by SIGTERM")])  # fmt: skip
def test_a_stop_signal_outside_any_loop_is_one_line(capsys, sig, status, said):
    """Ctrl-C or SIGTERM while a program loads or draws, where no loop is there to finish a step."""
    from dockbot.tasks import clear_errors

    @clear_errors
    def task(cfg):
        signal.raise_signal(sig)  # SIGINT: KeyboardInterrupt; SIGTERM: Stopped, both raised here
        raise AssertionError("not reached")

    # Python's own Ctrl-C handler, as a program started from a terminal has it (a shell's background job
    # starts with SIGINT ignored; conftest puts the handler back after the test).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    with pytest.raises(SystemExit) as stopped:
        task(OmegaConf.create({}))
    assert stopped.value.code == status
    assert capsys.readouterr().err.strip() == f"{said}; nothing more was written"
    assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN  # the program is ending: a second one is ignored
