"""bench/vision.py: the trained code beside PCA and FastICA of as many components, on the held-out crops."""

import json
import subprocess
import sys

import pytest
from conftest import ROOT


@pytest.mark.slow
def test_the_vision_bench_prints_the_code_pca_and_ica(vision_run):
    command = [sys.executable, "bench/vision.py", "--run", str(vision_run), "--fit-crops", "400"]
    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    rows = [json.loads(line) for line in result.stdout.splitlines() if line.startswith("{")]
    assert [row["method"].split(",")[0] for row in rows] == ["dockbot wake-sleep (W^bu)", "PCA", "FastICA"]
    assert all(set(row["fields"]) == {"localised", "oriented", "colour_selective"} for row in rows)
