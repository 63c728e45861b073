"""The training loop that every phase runs in (dockbot.phases.loop), apart from any phase."""

import io
import signal

import pytest

from dockbot.errors import DockbotError
from dockbot.phases.loop import LineProgress, PhaseLoop, progress_bar
from dockbot.phases.options import VisionPhase

PHASE = VisionPhase("test", log_every_steps=3, figure_every_steps=4, checkpoint_every_steps=5)


def run_loop(tmp_path, counters, total, on_step=None):
    saved, logged = [], []
    with PhaseLoop("test", tmp_path, PHASE, counters, "steps", total, saved.append) as loop:
        for _ in loop:
            counters["steps"] += 1
            if on_step:
                on_step(counters["steps"])
            if loop.due("log"):
                logged.append(counters["steps"])
    return saved, logged, loop


def test_the_loop_runs_to_the_budget_and_checkpoints_on_schedule(tmp_path):
    saved, logged, loop = run_loop(tmp_path, {"steps": 0}, 12)
    assert logged == [3, 6, 9, 12]
    assert saved == ["step_00000005.pt", "last.pt", "step_00000010.pt", "last.pt", "last.pt"]
    assert loop.seconds > 0 and (tmp_path / "tensorboard").is_dir()


def test_a_resumed_loop_keeps_the_schedule_of_the_original(tmp_path):
    saved, logged, _ = run_loop(tmp_path, {"steps": 7}, 12)  # as if resumed from step 7
    assert logged == [9, 12] and saved == ["step_00000010.pt", "last.pt", "last.pt"]


@pytest.mark.parametrize(
    ("sig", "status", "said"),
    [(signal.SIGINT, 130, "interrupted at 2 steps"), (signal.SIGTERM, 143, "stopped by SIGTERM at 2 steps")],
)
def test_ctrl_c_and_sigterm_checkpoint_between_steps_exit_128_plus_the_signal_and_ignore_a_second_one(
    tmp_path, capsys, sig, status, said
):
    def twice(step):  # the second signal comes while the loop finishes its step: it changes nothing
        if step == 2:
            signal.raise_signal(sig)
            signal.raise_signal(signal.SIGINT)

    with pytest.raises(SystemExit) as stopped:
        saved, _, _ = run_loop(tmp_path, {"steps": 0}, 12, on_step=twice)
    assert stopped.value.code == status
    assert f"{said}; continue with: python train.py resume=" in capsys.readouterr().err
    # The program is ending: a third signal is ignored (the tests' fixture gives the handlers back).
    assert all(signal.getsignal(s) is signal.SIG_IGN for s in (signal.SIGINT, signal.SIGTERM))
    signal.raise_signal(signal.SIGINT)


def test_an_error_in_a_step_closes_the_loop(tmp_path):
    handler = signal.getsignal(signal.SIGINT)

    def fail(step):
        if step == 4:
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        run_loop(tmp_path, {"steps": 0}, 12, on_step=fail)
    assert signal.getsignal(signal.SIGINT) is handler


def test_progress_to_a_file_is_a_line_every_few_seconds_not_a_bar():
    stream = io.StringIO()
    bar = progress_bar(100, 10, "vision", "step", stream)
    assert isinstance(bar, LineProgress)
    for _ in range(90):
        bar.update()
    bar.set_postfix(wake="0.5")
    bar.close()
    bar.close()
    lines = stream.getvalue().splitlines()
    assert len(lines) == 1 and lines[0].startswith("vision: 100/100 step (") and lines[0].endswith(" wake=0.5")
    often = LineProgress(10, 0, "rl", "step", stream := io.StringIO(), seconds=0.0)
    often.update(4)
    often.update(6)
    assert [line.split(" (")[0] for line in stream.getvalue().splitlines()] == ["rl: 4/10 step", "rl: 10/10 step"]


def test_progress_on_a_terminal_is_a_tqdm_bar():
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    bar = progress_bar(10, 0, "where", "step", Terminal())
    assert type(bar).__module__.startswith("tqdm")
    bar.close()


def test_a_checkpoint_folder_that_cannot_be_written_is_a_clear_error_before_any_step(tmp_path):
    (tmp_path / "checkpoints").write_text("a file where the folder should be")
    steps = []
    with pytest.raises(DockbotError, match=r"cannot write checkpoints into .*checkpoints: .*hydra\.run\.dir"):
        run_loop(tmp_path, {"steps": 0}, 12, on_step=steps.append)
    assert steps == []


def test_stale_temporary_files_of_a_killed_save_are_removed_at_the_start(tmp_path):
    (tmp_path / "checkpoints").mkdir()
    stale = tmp_path / "checkpoints" / ".last.pt.abc123.tmp"
    stale.write_bytes(b"half a checkpoint")
    run_loop(tmp_path, {"steps": 0}, 2)
    assert not stale.exists()


def test_failed_saves_keep_training_and_the_last_goes_to_a_rescue_folder(tmp_path, capsys):
    saved = []

    def checkpoint(name):
        if not name.startswith("/"):  # the run's own folder is full
            raise DockbotError(f"could not write the checkpoint {name}: No space left on device")
        saved.append(name)

    counters = {"steps": 0}
    rescued = "No space left on device; the trained run was saved to .*dockbot-rescue-"
    with pytest.raises(DockbotError, match=rescued), PhaseLoop("test", tmp_path, PHASE, counters, "steps", 12,
                                                               checkpoint) as loop:  # fmt: skip
        for _ in loop:
            counters["steps"] += 1
    assert counters["steps"] == 12  # the failed periodic saves at 5 and 10 did not stop the training
    assert capsys.readouterr().err.count("training goes on with the weights in memory") == 2
    assert len(saved) == 1 and saved[0].endswith("/last.pt")
