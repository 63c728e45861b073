"""Hydra sweeps: the joblib pool (threads per job), the Optuna study, the SLURM launcher config, hparams."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
import yaml
from conftest import TINY, require_extra, run_entry
from hydra import compose, initialize_config_dir
from hydra.core.hydra_config import HydraConfig
from omegaconf import OmegaConf

from dockbot.conf import CONFIG_DIR
from dockbot.tasks import launcher_share, set_threads

MULTIRUN = ["hydra.mode=MULTIRUN"]  # what -m sets; launcher shares apply to sweep jobs only
# Rates and budget small enough that a sweep job takes a few seconds.
SWEEP_TINY = [*TINY, "phase.eval.top_views=0"]


def compose_with_hydra(*overrides: str):
    """The train config with its ``hydra`` node, as a launcher's job sees it."""
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return compose(config_name="train", overrides=list(overrides), return_hydra_config=True)


@pytest.fixture
def hydra_job():
    """Make a composed config the running job's, as Hydra does inside a launcher; undo it afterwards."""

    def set_job(cfg) -> None:
        HydraConfig.instance().set_config(cfg)

    yield set_job
    HydraConfig.instance().cfg = None


def test_the_optuna_study_maximises_success_over_real_keys():
    require_extra("hydra_plugins.hydra_optuna_sweeper", "sweep")
    cfg = compose_with_hydra("hparams_search=rl_optuna")
    sweeper = cfg.hydra.sweeper
    assert sweeper._target_.endswith("OptunaSweeper") and sweeper.direction == "maximize"
    assert cfg.phase.name == "rl" and str(cfg.hydra.mode) == "RunMode.MULTIRUN"
    assert len(sweeper.params) >= 4
    for key in sweeper.params:  # every searched key must exist in the rl preset, or Optuna tunes nothing
        assert OmegaConf.select(cfg, key) is not None, key
    assert cfg.hydra.callbacks.multirun_config._target_ == "dockbot.sweeps.SaveMultirunConfig"


def test_the_slurm_launcher_composes_and_gives_each_job_its_cpus(hydra_job):
    require_extra("hydra_plugins.hydra_submitit_launcher", "sweep")
    cfg = compose_with_hydra(
        "launcher=slurm", "hydra.launcher.partition=cpu", "hydra.launcher.cpus_per_task=3", *MULTIRUN
    )
    launcher = cfg.hydra.launcher
    assert launcher._target_.endswith("SlurmLauncher")
    assert (launcher.partition, launcher.array_parallelism, launcher.gpus_per_node) == ("cpu", 32, 0)
    assert launcher.timeout_min > 0 and launcher.mem_gb > 0
    assert cfg.resume == "auto" and launcher.max_num_timeout > 0  # a requeued job continues in its own folder
    assert compose_with_hydra("launcher=slurm", "resume=null", *MULTIRUN).resume is None  # the command line rules
    hydra_job(cfg)
    assert launcher_share() == 3


@pytest.mark.parametrize(("n_jobs", "cores", "threads"), [(2, 16, 8), (-1, 16, 1), (-2, 16, 1), (4, 2, 1), (3, 8, 2)])
def test_a_joblib_job_gets_its_share_of_the_cores(hydra_job, monkeypatch, n_jobs, cores, threads):
    require_extra("hydra_plugins.hydra_joblib_launcher", "sweep")
    monkeypatch.setattr("dockbot.tasks.usable_cores", lambda: cores)
    hydra_job(compose_with_hydra("launcher=local_pool", f"hydra.launcher.n_jobs={n_jobs}", *MULTIRUN))
    assert launcher_share() == threads


def test_an_optuna_batch_smaller_than_the_pool_gets_more_threads(hydra_job, monkeypatch):
    require_extra("hydra_plugins.hydra_optuna_sweeper", "sweep")
    monkeypatch.setattr("dockbot.tasks.usable_cores", lambda: 16)
    hydra_job(compose_with_hydra("hparams_search=rl_optuna", "launcher=local_pool", "hydra.sweeper.n_jobs=2"))
    assert launcher_share() == 8  # two trials at a time share 16 cores, though the pool could take 16


def test_one_job_at_a_time_runs_on_one_thread_and_torch_threads_wins(hydra_job, monkeypatch):
    require_extra("hydra_plugins.hydra_joblib_launcher", "sweep")  # launcher=local_pool needs the plugin
    calls = []
    monkeypatch.setattr("torch.set_num_threads", calls.append)
    hydra_job(compose_with_hydra())
    assert launcher_share() is None
    hydra_job(compose_with_hydra("launcher=local_pool"))  # a single run with a pool launcher named
    assert launcher_share() is None
    default = OmegaConf.create({"torch_threads": None})
    set_threads(default)
    cfg = OmegaConf.create({"torch_threads": 3})
    set_threads(cfg)
    assert calls == [1, 3] and (default.torch_threads, cfg.torch_threads) == (1, 3)  # recorded in the config


def _has_hparams(run: Path) -> bool:
    events = [p.read_bytes() for p in (run / "tensorboard").rglob("events.out.tfevents.*")]
    return any(b"_hparams_/session_start_info" in e and b"eval/success_rate" in e for e in events)


@pytest.mark.slow
def test_a_basic_multirun_sweeps_a_preset_key_and_seeds(tmp_path):
    sweep = tmp_path / "sweep"
    result = run_entry("train.py", "-m", *SWEEP_TINY, "rl.learner.motor_rate=0.02,0.04", "seed=3",
                       f"hydra.sweep.dir={sweep}")  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    assert (sweep / "multirun.yaml").is_file()
    jobs = [yaml.safe_load((sweep / str(n) / "resolved_config.yaml").read_text()) for n in range(2)]
    assert [(j["rl"]["learner"]["motor_rate"], j["seed"]) for j in jobs] == [(0.02, 3), (0.04, 3)]
    assert all(j["torch_threads"] == 1 for j in jobs)  # one job at a time: the default, recorded
    assert all(j["matmul_precision"] in ("ieee", "bf16") for j in jobs)  # auto, recorded as resolved
    assert all(_has_hparams(sweep / str(n)) for n in range(2))


@pytest.mark.slow
def test_a_diverging_sweep_job_returns_its_worst_value_and_the_sweep_goes_on(tmp_path):
    sweep = tmp_path / "sweep"
    result = run_entry("train.py", "-m", *SWEEP_TINY, "rl.learner.critic_rate=1e6,0.04",
                       f"hydra.sweep.dir={sweep}")  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    assert "rl training diverged" in result.stderr and "this sweep job returns 0.0" in result.stderr
    assert not (sweep / "0" / "eval.json").exists() and (sweep / "1" / "eval.json").is_file()
    alone = run_entry("train.py", *SWEEP_TINY, "rl.learner.critic_rate=1e6", "rl.learner.motor_rate=1e6",
                      f"hydra.run.dir={tmp_path / 'alone'}")  # fmt: skip
    assert alone.returncode == 2 and "error: rl training diverged" in alone.stderr  # outside a sweep: an error


@pytest.mark.slow
def test_a_two_job_joblib_multirun_gives_each_job_half_the_cores(tmp_path):
    require_extra("hydra_plugins.hydra_joblib_launcher", "sweep")
    sweep = tmp_path / "sweep"
    result = run_entry("train.py", "-m", "launcher=local_pool", "hydra.launcher.n_jobs=2", *SWEEP_TINY,
                       "seed=0,1", f"hydra.sweep.dir={sweep}")  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    assert (sweep / "multirun.yaml").is_file()
    cores = len(os.sched_getaffinity(0))
    expected = cores // 2 if cores >= 2 else 1
    for job, seed in (("0", 0), ("1", 1)):
        config = yaml.safe_load((sweep / job / "resolved_config.yaml").read_text())
        assert (config["seed"], config["torch_threads"]) == (seed, expected)
        assert (sweep / job / "eval.json").is_file() and _has_hparams(sweep / job)


@pytest.mark.slow
def test_an_optuna_study_runs_and_reports_its_best_trial(tmp_path):
    require_extra("hydra_plugins.hydra_optuna_sweeper", "sweep")
    sweep = tmp_path / "study"
    result = run_entry("train.py", "hparams_search=rl_optuna", "hydra.sweeper.n_trials=2", *SWEEP_TINY,
                       f"hydra.sweep.dir={sweep}")  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    best = yaml.safe_load((sweep / "optimization_results.yaml").read_text())
    successes = [json.loads((sweep / job / "eval.json").read_text())["success_rate"] for job in ("0", "1")]
    assert best["best_value"] == max(successes)
    assert set(best["best_params"]) == set(compose_with_hydra("hparams_search=rl_optuna").hydra.sweeper.params)
    assert (sweep / "multirun.yaml").is_file() and _has_hparams(sweep / "0")
