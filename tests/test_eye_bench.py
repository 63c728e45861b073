"""bench/eye.py: leave-one-photo-out on a small folder, each fold trained without its test photo."""

import json

import cv2
import numpy as np
import pytest
from conftest import VISION_TINY, WHERE_TINY, run_entry

TINY = [o for o in VISION_TINY + WHERE_TINY if not o.startswith(("phase=", "phase."))]


def _photos(folder, count):
    rng = np.random.default_rng(0)
    for i in range(count):
        smooth = cv2.GaussianBlur(rng.integers(0, 255, (64, 96, 3), dtype=np.uint8), (0, 0), 3)
        cv2.imwrite(str(folder / f"p{i}.png"), smooth)


@pytest.mark.slow
def test_each_fold_holds_its_photo_out_and_the_bench_reports_the_worst(tmp_path, tiny_run):
    photos = tmp_path / "photos"
    photos.mkdir()
    _photos(photos, 3)
    args = ["--images-dir", str(photos), "--photos", "p0.png", "p2.png", "--count", "40",
            "--out", str(tmp_path / "runs"), "--rl", str(tiny_run), "--episodes", "5", "--distractors", "3",
            "--eye", "deep=where.network.what_input=deep"]  # fmt: skip
    result = run_entry("bench/eye.py", *args, *[f"--override={o}" for o in TINY])
    assert result.returncode == 0, result.stderr
    lines = [json.loads(line) for line in result.stdout.splitlines() if line.startswith("{")]
    summaries = [r for r in lines if r.get("summary")]
    lines = [r for r in lines if not r.get("summary")]
    rows, loops = [r for r in lines if "set" in r], [r for r in lines if "contrast" in r]
    assert sorted((r["photo"], r["contrast"], r["distractors"]) for r in loops) == [
        (p, c, d) for p in ("p0.png", "p2.png") for c, d in ((0.5, 0), (1.0, 0), (1.0, 3))
    ]
    assert all(0 <= r["vision_success"] <= 1 and 0 <= r["oracle_success"] <= 1 for r in loops)
    assert {(r["photo"], r["validation"]) for r in rows} == {("p0.png", "p2.png"), ("p2.png", "p1.png")}
    methods = ("dockbot eye", "eye deep", "HSV threshold")
    assert {(r["set"], r["method"]) for r in rows} == {(s, m) for s in ("clean", "distractor") for m in methods}
    for fold, test, validation in (("fold_p0", "p0.png", "p2.png"), ("fold_p2", "p2.png", "p1.png")):
        where = json.loads((tmp_path / "runs" / fold / "where" / "eval.json").read_text())
        assert where["held_out"] == [test] and where["validation"] == [validation]
        assert test not in where["trained_on"] and validation not in where["trained_on"]
        deep = json.loads((tmp_path / "runs" / fold / "where_deep" / "eval.json").read_text())
        assert deep["hierarchy_steps"] == 60 and deep["vision_checkpoint"] == where["vision_checkpoint"]  # one vision
    assert "**worst**" in result.stdout and "**mean**" in result.stdout
    # The summaries as JSON lines too, worst first: each column's largest rate over the folds.
    eye = [r for r in summaries if r.get("method") == "dockbot eye" and r["set"] == "clean"]
    assert [r["photo"] for r in eye] == ["worst", "mean"] and summaries[0]["photo"] == "worst"
    clean = [r for r in rows if r["method"] == "dockbot eye" and r["set"] == "clean"]
    assert eye[0]["false_rate"] == max(r["false_rate"] for r in clean)
    assert [r["loop"] for r in summaries if "loop" in r] == ["worst", "mean"]


def test_a_bad_eye_spec_is_a_usage_error(tmp_path):
    result = run_entry("bench/eye.py", "--eye", "local=where=onelayer")
    assert result.returncode == 2 and "--eye takes NAME=OVERRIDE" in result.stderr and "Traceback" not in result.stderr


def test_the_bench_needs_three_photos(tmp_path):
    _photos(tmp_path, 2)
    result = run_entry("bench/eye.py", "--images-dir", str(tmp_path))
    assert result.returncode == 2 and "at least 3 photos" in result.stderr and "Traceback" not in result.stderr
