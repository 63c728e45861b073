"""bench/eye_speed.py: the eye's batched rate and one camera frame's latency, printed as JSON and a table."""

import json

from conftest import run_entry


def test_the_speed_bench_times_the_eye_both_ways(where_run):
    result = run_entry("bench/eye_speed.py", "--run", str(where_run), "--seconds", "0.2", "--frames", "5")
    assert result.returncode == 0, result.stderr
    record = json.loads(next(line for line in result.stdout.splitlines() if line.startswith("{")))
    assert record["eye"] == "drive" and record["threads"] == 1 and record["batch"] == 100
    assert record["frames_per_second"] > 0 and 0 < record["frame_ms_median"] <= record["frame_ms_p95"]
    assert "| drive | 1 |" in result.stdout


def test_bad_speed_bench_options_are_usage_errors(where_run):
    result = run_entry("bench/eye_speed.py", "--run", str(where_run), "--batch", "0")
    assert result.returncode == 2 and "must be >= 1" in result.stderr and "Traceback" not in result.stderr
