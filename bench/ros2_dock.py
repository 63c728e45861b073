"""Benchmark deploy.py robot=ros2 against the fake ROS 2 base: docking on seeded starts, command rate, stop time.

    .venv-ros/bin/python bench/ros2_dock.py --rl outputs/all/<run>/rl --eye outputs/all/<run>/where
    .venv-ros/bin/python bench/ros2_dock.py --rl ... --eye ... --episodes 20 --latency 0 --mode step

Each start runs the fake base (``dockbot.robots.fake_base``, the default camera) and ``deploy.py robot=ros2``
as two ROS 2 processes on this host (``--parallel`` pairs at a time, each on its own ROS domain). By
default the base is a real one (``--mode hold``): it holds each command over real time, each command
taking effect up to ``--jitter`` s late, and its camera (30 Hz) shows the pose of ``--latency`` s ago;
each latency given is one row. A start counts as docked only if the gripper command came while the base
stood still on a pose the world calls docked; a gripper command anywhere else is a false dock. The starts
are the first ``--episodes`` of the rl evaluation's seeded set (12345). Then ``--silence-runs`` runs
where the base goes silent 0.5 s after the first move measure the time from sensor silence to the first
zero command (target: the 0.5 s timeout plus one command period). ``--replay-runs`` starts run with
``robot.record=true`` and each bag is replayed by ``deploy.py robot=video robot.source=<bag>``: the
decisions taken again identical to those recorded (target: all). The same starts in the simulator with
the same eye (read out as the driver reads it: the ideal camera, or ``--calibration``) are the reference row.
It prints a short JSON line per run, a table, and the table's rows as JSON lines (``"summary"``: ros2, simulator,
silence).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import statistics
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# --drive fast: a quicker drive than the shipped defaults (conf/robot/ros2.yaml, --drive default), so that
# hundreds of starts fit in a bench run; the moves are the same size either way.
DRIVES = {"fast": ["robot.rate_hz=20", "robot.drive.linear_speed=0.09", "robot.drive.angular_speed=1.0",
                   "robot.drive.max_angular=1.0"], "default": [], "custom": []}  # fmt: skip
# (custom: the driver's arguments carry the whole drive)
CAMERA_HZ = 30.0
DEBUG_RATE_HZ = 10.0  # the debug topics' rows: the shipped command rate
DEBUG_OFF = [f"robot.debug.{key}_topic=null" for key in ("eye_input", "where", "percept", "decision", "diagnostics")]


def episode(start: list[float], rl: str, eye: str, folder: Path, domain: int, *base_args: str,
            driver_args: tuple = (), drive: str = "fast") -> dict:  # fmt: skip
    """One run of the two peers on ROS domain ``domain``; the fake base's result and the driver's summary."""
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_DOMAIN_ID": str(domain),
           "ROS_LOG_DIR": str(folder / "ros_log"), "PYTHONPATH": str(ROOT)}  # fmt: skip
    result = folder / "base.json"
    duration = 180 if drive == "default" else 60  # an episode that has not ended by then is a timeout
    base = subprocess.Popen([sys.executable, "-m", "dockbot.robots.fake_base", "--start", ",".join(map(str, start)),
                             "--out", str(result), "--duration", str(duration), "--sensor-hz", str(CAMERA_HZ),
                             *base_args],
                            cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    driver = subprocess.Popen([sys.executable, str(ROOT / "deploy.py"), "robot=ros2", f"checkpoint={rl}",
                               f"eye={eye}", *DRIVES[drive], f"robot.max_run_s={duration + 10}", *driver_args,
                               f"hydra.run.dir={folder / 'run'}"],
                              cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        try:
            base.wait(timeout=duration + 30)  # the base ends the episode (hit, lost, gripper or its duration)
        except subprocess.TimeoutExpired:  # it wrote its result but hangs in shutting ROS down
            base.kill()
        try:
            driver.wait(timeout=3)
        except subprocess.TimeoutExpired:  # it cannot know the episode ended: stop it as a user would
            driver.send_signal(signal.SIGINT)
        try:
            out, err = driver.communicate(timeout=30)
        except subprocess.TimeoutExpired:  # a driver that has not ended 30 s after Ctrl-C: counted, not fatal
            driver.kill()
            out, err = driver.communicate()
            err = f"the driver had not ended 30 s after SIGINT (killed)\n{err}"
    finally:
        base.kill()
        driver.kill()
    ended = driver.returncode in (0, 3, 130)  # docked, its run time over, or stopped (robots/ros2.py EXIT_STATUS)
    summary = json.loads(out.strip().splitlines()[-1]) if ended else {"error": err}
    return {"driver": summary, "base": json.loads(result.read_text()) if result.is_file() else None}


def replay(bag: Path, folder: Path) -> dict:
    """``deploy.py robot=video`` on a driver's bag: its summary (decisions, identical, first difference)."""
    done = subprocess.run([sys.executable, str(ROOT / "deploy.py"), "robot=video", f"robot.source={bag}",
                           "robot.video=false", f"hydra.run.dir={folder}"],
                          cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, capture_output=True, text=True,
                          timeout=600)  # fmt: skip
    if done.returncode != 0:
        return {"error": done.stderr.strip().splitlines()[-1] if done.stderr.strip() else f"exit {done.returncode}"}
    return json.loads(done.stdout.strip().splitlines()[-1])


def replay_row(replays: list[dict]) -> dict:
    """The replays' totals: runs, decisions, identical, the share, the runs with every decision identical."""
    good = [r for r in replays if "error" not in r]
    decisions, same = sum(r["decisions"] for r in good), sum(r["identical"] for r in good)
    return {"summary": "replay", "runs": len(replays), "replayed": len(good), "decisions": decisions,
            "identical": same, "identical_share": round(same / decisions, 4) if decisions else None,
            "runs_all_identical": sum(r["identical"] == r["decisions"] for r in good)}  # fmt: skip


def run_line(run: dict, **labels) -> str:
    """One run as a short JSON line: how it ended, on both sides, the command rate and the decision latency."""
    driver, base = run["driver"], run["base"] or {}
    latency = (driver.get("decision_latency_ms") or {}).get("median")
    return json.dumps({**labels, "base": base.get("outcome", "no result"), "driver": driver.get("outcome", "error"),
                       "decisions": driver.get("decisions"), "seconds": driver.get("seconds"),
                       "command_hz": base.get("command_rate_hz"), "latency_ms": latency})  # fmt: skip


def outcomes(runs: list[dict]) -> dict:
    """Docked (on a still, truly docked pose), false docks, the other outcomes and the command rate of runs."""
    ends = [r["base"]["outcome"] if r["base"] else "no result" for r in runs]
    rates = [r["base"]["command_rate_hz"] for r in runs if r["base"]]
    seconds = [r["driver"]["seconds"] for r, end in zip(runs, ends, strict=True) if end == "docked"]
    return {"episodes": len(runs), "docked": ends.count("docked"), "false_dock": ends.count("false_dock"),
            "others": {end: ends.count(end) for end in sorted(set(ends)) if end not in ("docked", "false_dock")},
            "median_command_hz": round(statistics.median(rates), 2) if rates else None,
            "median_seconds_docked": round(statistics.median(seconds), 1) if seconds else None}  # fmt: skip


def run_medians(done: list[dict], timing: str) -> list[float]:
    """Each run's median of one of the driver's timings (``summary.json``'s ``<timing>_ms``), where it has one."""
    return [r["driver"][f"{timing}_ms"]["median"] for r in done
            if (r["driver"].get(f"{timing}_ms") or {}).get("median") is not None]  # fmt: skip


def debug_rows(runs: dict[str, list[dict]]) -> dict[str, dict]:
    """Per debug setting: the runs, docked, the median command gap (ms) and its excess over the period, the timings.

    The decision latency (frame stamp to command) of a run lies anywhere within a camera period by how its
    frames fall between its ticks; its compute (the tick's start to the command) is the part the driver's
    own work changes, so the two settings' computes tell what the debug topics add.
    """
    rows = {}
    for setting, done in runs.items():
        gaps = [1e3 / r["base"]["command_rate_hz"] for r in done if r["base"] and r["base"]["command_rate_hz"]]
        gap = statistics.median(gaps) if gaps else math.nan
        latencies, computes, views = (run_medians(done, t) for t in ("decision_latency", "decision_compute",
                                                                        "debug_view"))  # fmt: skip
        rows[setting] = {"summary": "debug", "debug_topics": setting, "runs": len(done),
                         "docked": outcomes(done)["docked"], "median_gap_ms": round(gap, 2),
                         "gap_over_period_pct": round(100 * (gap * DEBUG_RATE_HZ / 1e3 - 1), 2),
                         "median_latency_ms": round(statistics.median(latencies), 2) if latencies else math.nan,
                         "latency_ms_runs": sorted(round(v, 1) for v in latencies),
                         "median_compute_ms": round(statistics.median(computes), 3) if computes else None,
                         "compute_ms_runs": sorted(round(v, 2) for v in computes),
                         "median_debug_view_ms": round(statistics.median(views), 3) if views else None}  # fmt: skip
    return rows


def main() -> None:
    """Run the starts at each latency, the silence runs and the debug runs; print JSON lines and a summary table."""
    import torch
    from omegaconf import OmegaConf

    from dockbot.evaluation import run_episodes
    from dockbot.runtime.calibration import ReadoutCalibration, dock_margin_setting
    from dockbot.runtime.eye import load_eye
    from dockbot.runtime.pilot import ChainedNetwork
    from dockbot.runtime.policy import greedy_policy, load_rl_model
    from dockbot.runtime.tracking import TargetTracker
    from dockbot.world.camera import Camera, CameraConfig
    from dockbot.world.starts import fixed_starts

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rl", required=True)
    parser.add_argument("--eye", required=True)
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--mode", choices=["hold", "step"], default="hold", help="the fake base's --mode")
    parser.add_argument("--latency", default="0,0.033", help="camera latencies (s), one row each; none: no rows")
    parser.add_argument("--jitter", type=float, default=0.02, help="hold: commands take effect up to this late (s)")
    parser.add_argument("--parallel", type=int, default=2, help="pairs of peers at a time")
    parser.add_argument("--drive", choices=["default", "fast"], default="fast", help="the driver's speeds (DRIVES)")
    parser.add_argument("--silence-runs", type=int, default=5)
    parser.add_argument("--debug-runs", type=int, default=20, help="starts run with the debug topics off and on")
    parser.add_argument("--replay-runs", type=int, default=5, help="starts recorded (robot.record=true) and replayed")
    parser.add_argument("--calibration", help="the driver's robot.calibration (a calibration.json of deploy.py "
                        "robot=sim); the simulator's row reads the eye the same way")  # fmt: skip
    args = parser.parse_args()
    model = load_rl_model(args.rl)
    starts = fixed_starts(model.world, args.episodes, 12345).tolist()
    field = model.world.field_width, model.world.field_height
    calibration = ReadoutCalibration.load(args.calibration, *field) if args.calibration else None
    network = ChainedNetwork(load_eye(args.eye), model.encoder, model.network, calibration=calibration)
    calibrated = (f"robot.calibration={Path(args.calibration).resolve()}",) if args.calibration else ()
    # The simulator's rows decide as the driver does, with its shipped settings: tracking, search, and (the
    # second row) docking judged by its perception with robot.dock_margin.
    robot = OmegaConf.load(ROOT / "dockbot" / "conf" / "robot" / "ros2.yaml")
    margin = dock_margin_setting(robot.dock_margin, calibration, model.world, "robot.dock_margin")
    sims = {}
    for judge, dock_margin in (("the world", None), ("its perception", margin)):
        tracker = TargetTracker(model.world, len(starts), robot.track_steps)
        perceive = network.perception(Camera(CameraConfig(), model.world), tracker=tracker)
        sims[judge] = run_episodes(model.world, model.encoder, greedy_policy(model.network), torch.tensor(starts),
                                   torch.Generator().manual_seed(0), perceive=perceive, on_action=tracker.moved,
                                   search_steps=robot.search_steps, dock_margin=dock_margin)  # fmt: skip
    rows = {}
    with tempfile.TemporaryDirectory() as scratch, ThreadPoolExecutor(args.parallel) as pool:
        for latency in [] if args.latency == "none" else (float(v) for v in args.latency.split(",")):
            base_args = ("--mode", args.mode, "--latency", str(latency), "--jitter", str(args.jitter))
            jobs = [pool.submit(episode, start, args.rl, args.eye, Path(scratch) / f"l{latency}_e{i}", 1 + i % 100,
                                *base_args, "--seed", str(i), driver_args=calibrated, drive=args.drive)
                    for i, start in enumerate(starts)]  # fmt: skip
            runs = []
            for start, job in zip(starts, jobs, strict=True):  # each printed as it is done: nothing lost on a crash
                runs.append(job.result())
                print(run_line(runs[-1], latency=latency, start=[round(v, 3) for v in start]), flush=True)
            rows[latency] = outcomes(runs)
        silences = []
        for i in range(args.silence_runs):
            result = episode([14.0, 0.5 * (i - 2), 0.0], args.rl, args.eye, Path(scratch) / f"s{i}", 101 + i,
                             "--mode", args.mode, "--silent-after", "0.5",
                             driver_args=("robot.max_run_s=4", *calibrated), drive=args.drive)  # fmt: skip
            silences.append(result["base"]["zero_after_silence_s"] if result["base"] else None)
            print(run_line(result, silence=i, zero_after_silence_s=(result["base"] or {}).get("zero_after_silence_s")),
                  flush=True)  # fmt: skip
        # Off and on in turn, one pair at a time, so that both see the same host.
        rate = [arg for arg in DRIVES[args.drive] if not arg.startswith("robot.rate_hz=")] + [
            f"robot.rate_hz={DEBUG_RATE_HZ:g}"]  # fmt: skip
        debug_runs: dict[str, list[dict]] = {"off": [], "on": []}
        base_args = ("--mode", args.mode, "--latency", "0", "--jitter", str(args.jitter), "--period",
                     str(1 / DEBUG_RATE_HZ))  # fmt: skip
        for i, start in enumerate(starts[: args.debug_runs]):
            for setting, extra in (("off", DEBUG_OFF), ("on", [])):
                folder = Path(scratch) / f"d{setting}{i}"
                result = episode(start, args.rl, args.eye, folder, 111 + i % 50, *base_args, "--seed", str(i),
                                 driver_args=(*calibrated, *rate, *extra), drive="custom")  # fmt: skip
                debug_runs[setting].append(result)
                print(run_line(result, debug_topics=setting, start=[round(v, 3) for v in start]), flush=True)
        debugs = debug_rows(debug_runs)
        replays = []
        for i, start in enumerate(starts[: args.replay_runs]):
            folder = Path(scratch) / f"r{i}"
            result = episode(start, args.rl, args.eye, folder, 161 + i % 30, "--mode", args.mode, "--latency", "0",
                             "--jitter", str(args.jitter), "--seed", str(i),
                             driver_args=(*calibrated, "robot.record=true"), drive=args.drive)  # fmt: skip
            bag = folder / "run" / "run.mcap"
            replays.append(replay(bag, folder / "replay") if bag.is_file() else {"error": f"no bag at {bag}"})
            print(run_line(result, replay=i, start=[round(v, 3) for v in start], replayed=replays[-1]), flush=True)
        replayed = replay_row(replays)
    drive = " ".join(DRIVES[args.drive]) or "the shipped defaults"
    print(f"\nfake base --mode {args.mode}, jitter {args.jitter} s, {CAMERA_HZ:g} Hz camera; driver: {drive}")
    print("| camera latency | docked | false docks | other ends | median command rate | median s to dock |")
    print("|---|---|---|---|---|---|")
    for latency, row in rows.items():
        print(f"| {latency:g} s | {row['docked']} / {row['episodes']} | {row['false_dock']} | {row['others']} | "
              f"{row['median_command_hz']} Hz | {row['median_seconds_docked']} |")  # fmt: skip
    reading = "calibrated read-out" if calibration else "ideal camera"
    for judge, sim in sims.items():
        summary = sim.summary()["outcomes"]
        print(f"simulator, same starts, same eye ({reading}), docking judged by {judge}: {summary['docked']} / "
              f"{args.episodes} docked, {summary['false_dock']} false docks")  # fmt: skip
    print(f"robot.dock_margin: {margin} px")
    print(f"stop after sensor silence (s): {', '.join(f'{s:.3f}' for s in silences if s is not None)}")
    for row in debugs.values():
        print(f"debug topics {row['debug_topics']} ({DEBUG_RATE_HZ:g} Hz, {row['runs']} starts): {row['docked']} "
              "docked, "
              f"median command gap {row['median_gap_ms']} ms ({row['gap_over_period_pct']:+}% of the period), "
              f"median decision latency {row['median_latency_ms']} ms (compute {row['median_compute_ms']} ms), "
              f"debug view {row['median_debug_view_ms']} ms a decision")  # fmt: skip
    print(
        f"recorded and replayed ({replayed['replayed']} of {replayed['runs']} runs): {replayed['identical']} of "
        f"{replayed['decisions']} decisions identical, {replayed['runs_all_identical']} runs all identical"
    )
    # The table's rows as JSON lines too, for a record (bench/record.py).
    for latency, row in rows.items():
        print(json.dumps({"summary": "ros2", "robot": f"fake base, camera latency {latency:g} s", **row}))
    for judge, sim in sims.items():
        summary = sim.summary()["outcomes"]
        print(json.dumps({"summary": "simulator", "robot": f"simulator, docking judged by {judge}",
                          "episodes": args.episodes, "docked": summary["docked"],
                          "false_dock": summary["false_dock"]}))  # fmt: skip
    stops = [s for s in silences if s is not None]
    print(json.dumps({"summary": "silence", "runs": len(silences), "stopped": len(stops),
                      "max_zero_after_silence_s": round(max(stops), 3) if stops else None}))  # fmt: skip
    for row in debugs.values():
        print(json.dumps(row))
    print(json.dumps(replayed))


if __name__ == "__main__":
    main()
