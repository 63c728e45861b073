"""The docs' figures come from recorded runs (docs/hooks/includes.py, bench/record.py), and the pages say what is."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, load_script

DOCS = ROOT / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md") if "api" not in p.parts and p.name != "changelog.md")
# A measured figure: a number with a decimal point, or a percentage. Section numbers ("Section 2.1") and
# versions ("Python 3.10") are not.
FIGURE = re.compile(r"(?<![\w.])\d+\.\d+(?![\w.])|\d\s*%")
SECTION = re.compile(r"\b(Sections?|Eqs?\.|Figs?\.|Python|CPython)\s+\d+(\.\d+)*")
CODE_SPAN = re.compile(r"`[^`]*`")
ISSUE = re.compile(r"\bissues?\s+#?\d+", re.IGNORECASE)


@pytest.fixture(scope="module")
def hook():
    return load_script("docs/hooks/includes.py", "docs_includes_hook")


@pytest.fixture
def root(tmp_path: Path) -> Path:
    """A repository root holding one record, ``job``, with a run row and two scene rows."""
    (tmp_path / "bench" / "records").mkdir(parents=True)
    record = {
        "name": "job", "command": "python bench/main_job.py", "commit": "0123456789abcdef", "dirty": False,
        "date": "2026-12-23T20:00:00+00:00", "host": {"cpu": "A CPU", "simd": ["avx2"], "cores": 2, "load_before": 0.5},
        "rows": [
            {"run": "quiet", "total_seconds": 336.44, "fields": {"localised": 0.25}},
            {"run": "quiet", "scene": "plain", "success": 0.986, "summary": True},
            {"run": "quiet", "scene": "busy", "success": 0.9944},
        ],
    }  # fmt: skip
    (tmp_path / "bench" / "records" / "job.json").write_text(json.dumps(record))
    return tmp_path


def prose(text: str) -> list[str]:
    """The lines of a Markdown text outside fenced code blocks."""
    lines, fenced = [], False
    for line in text.splitlines():
        if re.match(r"^\s*(```|~~~)", line):
            fenced = not fenced
        elif not fenced:
            lines.append(line)
    return lines


NOT_MEASURED = re.compile(r"^\s*<!--\s*not measured\b.*-->\s*$")


def hand_written_figures(text: str) -> list[str]:
    """The table lines of a page's source that hold a measured figure (generated tables are markers, not lines).

    A table of design values (the paper's constants, say) is declared so by a line ``<!-- not measured: ... -->``
    right above it.
    """
    found, previous, exempt = [], "", False
    for line in prose(text):
        if line.lstrip().startswith("|"):
            if not previous.lstrip().startswith("|"):  # a table's first line
                exempt = bool(NOT_MEASURED.match(previous))
            bare = SECTION.sub("", CODE_SPAN.sub("", line))
            if not exempt and FIGURE.search(bare):
                found.append(line)
        if line.strip():
            previous = line
    return found


def test_a_record_marker_becomes_a_table_with_its_provenance(hook, root):
    table = hook.record_table(
        'job row.scene "columns=scene:unseen scene,success:docked of 1000:of1000,success::pct"', root
    )
    lines = table.splitlines()
    assert lines[:4] == ["| unseen scene | docked of 1000 | success |", "|---|---|---|", "| plain | 986 | 98.6% |",
                         "| busy | 994 | 99.4% |"]  # fmt: skip
    assert lines[-1] == ("*Record `bench/records/job.json`: `python bench/main_job.py` at `0123456`, A CPU (avx2), "
                         "2 cores, load 0.5, 2026-12-23.*")  # fmt: skip


def test_filters_formats_and_nested_fields(hook, root):
    assert hook.record_value("job total_seconds:.0f", root) == "336"
    assert hook.record_value("job fields.localised:pct", root) == "25.0%"
    assert hook.record_value("job row.scene=busy success", root) == "0.9944"
    assert "busy" in hook.record_table("job row.scene no.summary columns=scene", root)
    assert "plain" not in hook.record_table("job row.scene no.summary columns=scene", root)
    assert "plain" in hook.record_table("job row.summary=yes columns=scene", root)


@pytest.mark.parametrize(
    ("kind", "spec", "message"),
    [
        ("record", "nothing", "no record bench/records/nothing.json"),
        ("record", "job row.scene=kitchen", "no row has"),
        ("record", "job columns=speed", "no selected row has the field 'speed'"),
        ("record", "job stray", "unknown words"),
        ("value", "job row.scene success", "2 rows of record job have 'success'"),
        ("value", "job total_seconds:wide", "format 'wide'"),
    ],
)
def test_a_marker_without_its_figure_is_an_error(hook, root, kind, spec, message):
    with pytest.raises(hook.RecordError, match=re.escape(message)):
        hook.render(kind, spec, root)


def test_a_hand_written_figure_is_found_unless_the_table_says_it_is_not_measured():
    table = "| run | docked |\n|---|---|\n| quiet | 98.6% |\n"
    assert hand_written_figures(table) == ["| quiet | 98.6% |"]
    assert hand_written_figures("<!-- not measured: the paper's constants -->\n\n" + table) == []
    assert hand_written_figures("| eq | gamma |\n|---|---|\n| Eq. 1 | `0.9` |\n") == []


def test_markers_in_code_stay_as_written(hook, root):
    page = "a <!-- value: job total_seconds -->\n```\n<!-- value: nothing -->\n```\n`<!-- value: nothing -->`\n"
    assert (
        hook.replace_markers(page, root) == "a 336.44\n```\n<!-- value: nothing -->\n```\n`<!-- value: nothing -->`\n"
    )


def test_an_expanded_file_is_refreshed_in_place(hook, root):
    stale = ("took <!-- value: job total_seconds:.0f -->300<!-- end --> s\n"
             "<!-- record: job row.scene columns=scene -->\nold\n<!-- end -->\n")  # fmt: skip
    fresh = hook.refresh_expanded(stale, root)
    assert fresh.startswith("took <!-- value: job total_seconds:.0f -->336<!-- end --> s\n")
    assert "| plain |" in fresh and "old" not in fresh and hook.refresh_expanded(fresh, root) == fresh


def test_the_changelog_page_includes_the_changelog(hook, root):
    (root / "CHANGELOG.md").write_text("see [the eye](docs/eye.md)\n")
    assert hook.include_changelog("<!-- changelog: CHANGELOG.md -->\n", root) == "see [the eye](eye.md)\n\n"
    with pytest.raises(hook.RecordError, match="no file NEWS.md"):
        hook.include_changelog("<!-- changelog: NEWS.md -->", root)


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(DOCS)) for p in PAGES])
def test_every_page_expands_from_the_records_and_writes_no_figure_by_hand(hook, page):
    text = page.read_text(encoding="utf-8")
    hook.replace_markers(text)  # raises on a missing record, row or field
    assert not hand_written_figures(text), f"{page.name}: results tables must come from a record marker"
    assert len(text.encode()) <= 20_000, f"{page.name} is {len(text.encode())} bytes; split it"
    assert not ISSUE.findall(text), f"{page.name} names an issue"


def test_the_readme_is_current_small_and_its_figures_come_from_records(hook):
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert hook.refresh_expanded(text) == text, "refresh it: python docs/hooks/includes.py --readme"
    assert len(text.encode()) <= 10_000
    outside = hook.EXPANDED.sub("", text)
    figures = [line for line in prose(outside) if FIGURE.search(SECTION.sub("", CODE_SPAN.sub("", line)))]
    assert not figures, f"figures in the README that no record gives: {figures}"
    assert not ISSUE.findall(text)


def test_no_code_or_config_names_an_issue():
    files = [*ROOT.glob("dockbot/**/*.py"), *ROOT.glob("dockbot/conf/**/*.yaml"), *ROOT.glob("bench/*.py"),
             ROOT / "train.py", ROOT / "deploy.py"]  # fmt: skip
    named = [f"{p.relative_to(ROOT)}: {m}" for p in files for m in ISSUE.findall(p.read_text(encoding="utf-8"))]
    assert not named


def test_every_record_names_its_run():
    records = sorted((ROOT / "bench" / "records").glob("*.json"))
    assert records, "no recorded runs in bench/records"
    for path in records:
        record = json.loads(path.read_text(encoding="utf-8"))
        assert record["name"] == path.stem and record["rows"], path.name
        assert re.fullmatch(r"[0-9a-f]{40}", record["commit"]) and record["dirty"] is False, path.name
        assert {"cpu", "simd", "cores", "load_before"} <= set(record["host"]) and record["date"], path.name


def test_a_bench_run_is_recorded_with_its_rows_and_host(tmp_path):
    bench = 'import json; print("table"); print(json.dumps({"run": "quiet", "docked": 0.99})); print("{not json")'
    command = [sys.executable, "bench/record.py", "tiny", "--allow-dirty", "--out", str(tmp_path), "--",
               "python", "-c", bench]  # fmt: skip
    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    record = json.loads((tmp_path / "tiny.json").read_text())
    assert record["rows"] == [{"run": "quiet", "docked": 0.99}] and record["name"] == "tiny"
    assert record["command"].endswith(f"python -c {bench}") and record["host"]["cores"] >= 1
    assert "table" in result.stdout  # the bench's own output passes through


def test_a_failed_or_silent_bench_writes_no_record(tmp_path):
    for bench, said in (("raise SystemExit(3)", "exited with 3"), ("print('no json')", "printed no JSON line")):
        command = [sys.executable, "bench/record.py", "tiny", "--allow-dirty", "--out", str(tmp_path), "--",
                   "python", "-c", bench]  # fmt: skip
        result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert result.returncode != 0 and said in result.stderr and not (tmp_path / "tiny.json").exists()
