import json
import signal
import subprocess
import sys
import time

import pytest
import torch
from conftest import ROOT, TINY, compose_train, tensorboard_tags, train_options

from dockbot.checkpoint import load_checkpoint, save_checkpoint
from dockbot.errors import DockbotError
from dockbot.phases.rl import train_rl
from dockbot.runtime.policy import load_rl_model
from dockbot.world.starts import fixed_starts


def test_short_run_writes_everything(tiny_run):
    summary = json.loads((tiny_run / "eval.json").read_text())
    assert summary["episodes"] == 20 and sum(summary["outcomes"].values()) == 20
    assert summary["env_steps"] >= 4000
    names = {p.name for p in (tiny_run / "checkpoints").iterdir()}
    assert {"last.pt", "step_0000002000.pt", "step_0000004000.pt"} <= names
    assert (tiny_run / "weights.png").is_file() and (tiny_run / "top_view_0.png").is_file()
    tags = tensorboard_tags(tiny_run)
    scalars = set(tags["scalars"])
    assert {"rl/success_rate", "rl/trial_length", "rl/abs_delta", "rl/outcomes/docked", "eval/success_rate"} <= scalars
    assert "rl/weights" in tags["images"]


def test_checkpoint_carries_config_and_rebuilds_identical_actions(tiny_run):
    payload = load_checkpoint(tiny_run / "checkpoints" / "last.pt", "rl")
    assert payload["config"]["rl"]["learner"]["num_robots"] == 8
    model = load_rl_model(tiny_run)
    assert model.network.weight.abs().sum() > 0  # it learnt something
    starts = fixed_starts(model.world, 50, 7)
    f = model.encoder.from_pose(starts[:, 0], starts[:, 1], starts[:, 2])
    again = load_rl_model(tiny_run / "checkpoints" / "last.pt")
    assert torch.equal(model.network.act(f, greedy=True)[0], again.network.act(f, greedy=True)[0])
    g1, g2 = torch.Generator().manual_seed(3), torch.Generator().manual_seed(3)
    assert torch.equal(model.network.act(f, generator=g1)[0], again.network.act(f, generator=g2)[0])


def test_resume_equals_uninterrupted_run(tiny_run, tmp_path):
    middle = tiny_run / "checkpoints" / "step_0000002000.pt"
    train_rl(train_options(f"resume={middle}"), tmp_path)
    resumed = load_checkpoint(tmp_path / "checkpoints" / "last.pt", "rl")["state"]["learner"]
    straight = load_checkpoint(tiny_run / "checkpoints" / "last.pt", "rl")["state"]["learner"]
    assert torch.equal(resumed["network"]["weight"], straight["network"]["weight"])
    assert torch.equal(resumed["world"]["x"], straight["world"]["x"])


def test_a_shorter_budget_stops_on_the_same_learning_curve(tiny_run, tmp_path):
    """The exploration schedule runs in env steps: a run of half the budget ends where the longer one was."""
    train_rl(train_options("rl.budget.env_steps=2000"), tmp_path)
    short = load_checkpoint(tmp_path / "checkpoints" / "last.pt", "rl")["state"]["learner"]
    long = load_checkpoint(tiny_run / "checkpoints" / "step_0000002000.pt", "rl")["state"]["learner"]
    assert torch.equal(short["network"]["weight"], long["network"]["weight"]) and short["env_steps"] == 2000


def test_a_run_in_which_no_trial_docks_says_it_collapsed_and_stops(tmp_path, capsys):
    summary = train_rl(train_options("phase.collapse_env_steps=8", "phase.eval.episodes=5"), tmp_path)
    assert summary["env_steps"] == 8 and summary["docked"] == 0  # one step of 8 robots: no trial can dock yet
    assert "no trial docked in the first 8 env steps" in summary["collapsed"]
    assert json.loads((tmp_path / "eval.json").read_text())["collapsed"] == summary["collapsed"]
    assert "warning: rl collapsed" in capsys.readouterr().out


def test_a_run_that_docked_early_and_then_never_again_has_collapsed_too():
    from dockbot.phases.rl import CollapseWatch

    watch, counters = CollapseWatch(100), {"env_steps": 0, "docked": 0, "docked_at": 0}
    verdicts = []
    for step, docks in enumerate([0, 1, 0, 0, 2, 0, 0, 0, 0, 0], start=1):  # steps of 30 env steps
        counters["env_steps"] = 30 * step
        verdicts.append(watch.observe(counters, torch.tensor([1] * docks + [2])))  # docks and one hit
    assert counters["docked"] == 3 and counters["docked_at"] == 150
    assert verdicts == [False] * 8 + [True, False]  # 100 env steps after the last dock (150), and only once
    assert "in the 100 env steps after the last dock (at 150)" in watch.message()


def test_a_run_that_ends_before_the_collapse_point_is_not_judged(tmp_path):
    # A docking window of a thousandth of a pixel: no trial can dock, whatever the random stream.
    options = train_options("rl.learner.near_start_share=0", "world.dock_max_fwd=0.001", "world.dock_max_abs_lat=0.001",
                            "rl.budget.env_steps=400", "phase.eval.episodes=5")  # fmt: skip
    summary = train_rl(options, tmp_path)
    assert summary["docked"] == 0 and summary["env_steps"] < 100_000  # none docked, but the window is 100 000
    assert summary["collapsed"] is None and summary["docked_at"] == 0


def test_more_robots_than_the_rates_are_stated_for_share_them():
    from dockbot.perception import PerceptConfig
    from dockbot.phases.rl_learner import ActorCriticLearner
    from dockbot.runtime.policy import LearnerConfig
    from dockbot.world.docking import WorldConfig

    def rates(robots: int) -> list[float]:
        config = LearnerConfig(num_robots=robots, critic_rate=0.04, motor_rate=0.02, rate_robots=64)
        return ActorCriticLearner(WorldConfig(), PerceptConfig(), config, seed=0).rates.tolist()

    assert rates(16) == rates(64) == pytest.approx([0.04] + [0.02] * 4)
    assert rates(256) == pytest.approx([0.01] + [0.005] * 4)


def test_same_seed_same_weights(tmp_path):
    overrides = ["rl.budget.env_steps=800", "phase.eval.episodes=5"]
    train_rl(train_options(*overrides), tmp_path / "a")
    train_rl(train_options(*overrides), tmp_path / "b")
    a = load_checkpoint(tmp_path / "a" / "checkpoints" / "last.pt", "rl")["state"]["learner"]["network"]["weight"]
    b = load_checkpoint(tmp_path / "b" / "checkpoints" / "last.pt", "rl")["state"]["learner"]["network"]["weight"]
    assert torch.equal(a, b)


def test_paper_preset_composes_to_the_paper_algorithm():
    cfg = compose_train("rl=paper")
    learner = cfg.rl.learner
    assert (learner.actor_rule, learner.trace_decay, learner.inverse_temperature, learner.gamma) == (
        "active",
        0,
        2,
        0.9,
    )
    assert cfg.rl.percept.heading_cells == 7


def test_lean_keeps_the_discount_it_was_chosen_with():
    """rl=lean builds on rl=default; its figures were measured with gamma 0.9, not the default's 0.95."""
    assert (compose_train("rl=lean").rl.learner.gamma, compose_train().rl.learner.gamma) == (0.9, 0.95)


def test_bad_learner_key_is_a_clear_error(tmp_path):
    with pytest.raises(DockbotError, match="rl.actor_rule"):
        train_rl(train_options("rl.learner.actor_rule=backprop"), tmp_path)


def test_divergence_is_a_clear_error(tmp_path):
    with pytest.raises(DockbotError, match="diverged"):
        train_rl(train_options("rl.learner.critic_rate=1e6", "rl.learner.motor_rate=1e6"), tmp_path)


def test_ctrl_c_saves_a_checkpoint_that_resumes_exactly(tiny_run, tmp_path, monkeypatch):
    from dockbot.phases.rl_learner import ActorCriticLearner

    step, calls = ActorCriticLearner.step, []

    def step_then_interrupt(self):
        calls.append(1)
        if len(calls) == 100:  # Ctrl-C arrives in the middle of the run
            signal.raise_signal(signal.SIGINT)
        return step(self)

    monkeypatch.setattr(ActorCriticLearner, "step", step_then_interrupt)
    with pytest.raises(SystemExit) as stopped:
        train_rl(train_options(), tmp_path / "a")
    assert stopped.value.code == 130
    monkeypatch.setattr(ActorCriticLearner, "step", step)
    saved = load_checkpoint(tmp_path / "a" / "checkpoints" / "last.pt", "rl")
    assert saved["state"]["counters"]["env_steps"] == 100 * 8
    assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN  # the stopped program ignores a second Ctrl-C
    signal.signal(signal.SIGINT, signal.default_int_handler)
    train_rl(train_options(f"resume={tmp_path / 'a'}"), tmp_path / "b")
    resumed = load_checkpoint(tmp_path / "b" / "checkpoints" / "last.pt", "rl")["state"]["learner"]
    straight = load_checkpoint(tiny_run / "checkpoints" / "last.pt", "rl")["state"]["learner"]
    assert torch.equal(resumed["network"]["weight"], straight["network"]["weight"])
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # given back after the run


def test_paper_preset_has_the_exact_shortcut_and_the_default_an_offset_one():
    assert compose_train("rl=paper").rl.learner.where_offset_px == 0
    assert compose_train().rl.learner.where_offset_px > 0


def test_where_offset_is_drawn_per_trial_and_kept_within_it():
    from dockbot.perception import PerceptConfig, decode_where
    from dockbot.phases.rl_learner import ActorCriticLearner
    from dockbot.runtime.policy import LearnerConfig
    from dockbot.world.docking import WorldConfig, target_in_view

    world = WorldConfig()
    config = LearnerConfig(num_robots=64, where_offset_px=0.5, window_tolerance=None)  # the tensor percept: p itself
    learner = ActorCriticLearner(world, PerceptConfig(), config, seed=0)
    assert 0.3 < float(learner.where_offset.std()) < 0.7
    for _ in range(30):
        before = learner.where_offset.clone()
        steps_before = learner.world.steps.clone()
        learner.step()
        going_on = learner.world.steps == steps_before + 1
        assert torch.equal(learner.where_offset[going_on], before[going_on])  # one offset a whole trial
        assert not torch.equal(learner.where_offset[~going_on], before[~going_on]) or going_on.all()
    fwd, lat = target_in_view(learner.world.x, learner.world.y, learner.world.phi)
    col, row, _ = decode_where(learner.percept[0])  # the Gaussian sits at the offset target
    inside = (fwd > 2) & (fwd < 14) & (lat.abs() < 10)
    assert torch.allclose(col[inside], (lat + learner.where_offset[:, 1] + 12)[inside], atol=1e-3)
    assert torch.allclose(row[inside], (16 - fwd - learner.where_offset[:, 0])[inside], atol=1e-3)
    exact = ActorCriticLearner(world, PerceptConfig(), LearnerConfig(num_robots=8, window_tolerance=None), seed=0)
    assert not exact.where_offset.any()
    assert torch.equal(exact.percept[0], exact.encoder.where_from_pose(exact.world.x, exact.world.y, exact.world.phi))


def test_a_negative_where_offset_is_a_clear_error(tmp_path):
    with pytest.raises(DockbotError, match="where_offset_px must not be negative"):
        train_rl(train_options("rl.learner.where_offset_px=-0.1"), tmp_path)


def signal_mid_run(command: list[str], run, sig: signal.Signals) -> tuple[int, str]:
    """Start ``command`` (a training run into ``run``), send ``sig`` once its loop has written its first
    checkpoint (after TINY's 2000 env steps, so mid-run however fast the machine); its status and stderr."""
    process = subprocess.Popen(command, cwd=ROOT, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not (run / "checkpoints" / "last.pt").is_file() and time.monotonic() < deadline:
            time.sleep(0.05)
        process.send_signal(sig)
        _, err = process.communicate(timeout=120)
    finally:
        process.kill()
    return process.returncode, err


def test_sigterm_keeps_the_checkpoint_and_says_how_to_resume(tmp_path):
    """``kill``, ``timeout``, systemd and SLURM stop a run with SIGTERM: it saves and exits 143, as on Ctrl-C."""
    run = tmp_path / "run"
    command = [sys.executable, str(ROOT / "train.py"), *TINY, "rl.budget.env_steps=100000000", f"hydra.run.dir={run}"]
    status, err = signal_mid_run(command, run, signal.SIGTERM)
    assert status == 143, err[-2000:]
    assert "stopped by SIGTERM at" in err and f"resume={run / 'checkpoints' / 'last.pt'}" in err
    saved = load_checkpoint(run / "checkpoints" / "last.pt", "rl")
    assert 0 < saved["state"]["counters"]["env_steps"] < 100000000


def test_a_requeue_signal_saves_then_hands_over_and_resume_auto_continues(tmp_path):
    """launcher=slurm: SIGUSR2 writes last.pt, then the launcher's own handler requeues; the same command continues."""
    run, marker = tmp_path / "run", tmp_path / "requeued"
    launcher = (f"import runpy, signal, sys\n"
                f"def requeue(signum, frame):  # as submitit's: record the requeue, then exit with -1\n"
                f"    open({str(marker)!r}, 'w').write('requeued')\n"
                f"    sys.exit(-1)\n"
                f"signal.signal(signal.SIGUSR2, requeue)\n"
                f"sys.argv = sys.argv[1:]\n"
                f"runpy.run_path(sys.argv[0], run_name='__main__')\n")  # fmt: skip
    # 40 000 env steps: the signal comes at 2000, and the resumed run has the rest to do.
    train = [str(ROOT / "train.py"), *TINY, "rl.budget.env_steps=40000", "resume=auto", f"hydra.run.dir={run}"]
    status, err = signal_mid_run([sys.executable, "-c", launcher, *train], run, signal.SIGUSR2)
    assert status == 255 and marker.read_text() == "requeued", err[-2000:]  # the launcher's exit
    assert "resume=auto: nothing to continue" in err and "stopped by SIGUSR2 at" in err and "requeues" in err
    saved = load_checkpoint(run / "checkpoints" / "last.pt", "rl")["state"]["counters"]["env_steps"]
    assert 0 < saved < 40000
    again = subprocess.run([sys.executable, *train], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and f"resume=auto: continuing {run / 'checkpoints' / 'last.pt'}" in again.stderr
    assert json.loads((run / "eval.json").read_text())["env_steps"] >= 40000


def test_a_checkpoint_folder_that_cannot_be_written_stops_the_run_at_once(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "checkpoints").write_text("a file where the folder should be")  # unwritable even for root
    started = time.monotonic()
    result = subprocess.run([sys.executable, str(ROOT / "train.py"), *TINY, "rl.budget.env_steps=100000000",
                             f"hydra.run.dir={run}"], capture_output=True, text=True, cwd=ROOT)  # fmt: skip
    assert result.returncode == 2 and time.monotonic() - started < 30
    assert "error: cannot write checkpoints into" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize(
    "spoil",
    [
        lambda state: state.pop("counters"),
        lambda state: state["learner"]["network"].update(weight=torch.zeros(3, 3)),
        lambda state: state["learner"].pop("world"),
    ],
)
def test_resuming_a_checkpoint_that_does_not_fit_is_one_clear_error(tiny_run, tmp_path, spoil):
    payload = load_checkpoint(tiny_run / "checkpoints" / "last.pt", "rl")
    spoil(payload["state"])
    spoiled = save_checkpoint(tmp_path / "spoiled.pt", "rl", payload["config"], payload["state"])
    message = r"spoiled\.pt does not match its config or is incomplete .*cannot be resumed"
    with pytest.raises(DockbotError, match=message):
        train_rl(train_options(f"resume={spoiled}"), tmp_path / "run")
