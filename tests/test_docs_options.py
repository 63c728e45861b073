"""The docs' generated option tables (docs/hooks/options.py) list every key of a config with its default."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml
from conftest import load_script
from omegaconf import OmegaConf

ROOT = Path(__file__).resolve().parents[1]


def load_hook():
    return load_script("docs/hooks/options.py", "docs_options_hook")


def flatten(tree, prefix=""):
    leaves = {}
    for key, value in tree.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict) and value:
            leaves.update(flatten(value, f"{path}."))
        else:
            leaves[path] = value
    return leaves


def table_rows(table: str) -> dict[str, str]:
    """Key -> default cell of a generated table (backticks and escaped pipes undone)."""
    rows = {}
    for line in table.splitlines()[2:]:
        cells = [cell.strip() for cell in re.split(r"(?<!\\)\|", line)[1:-1]]
        key, default = (cell.strip("`").replace("\\|", "|") for cell in cells[:2])
        rows[key] = default
    return rows


@pytest.mark.parametrize("prefix", ["", "where"])
def test_where_table_has_every_key_with_its_value(prefix):
    hook = load_hook()
    table = hook.options_table("conf/where/default.yaml", prefix, ROOT)
    rows = table_rows(table)
    loaded = flatten(OmegaConf.to_container(OmegaConf.load(ROOT / "conf/where/default.yaml"), resolve=False))
    assert len(loaded) > 30
    for key, value in loaded.items():
        name = f"{prefix}.{key}" if prefix else key
        assert name in rows, f"{name} is missing from the table"
        assert yaml.safe_load(rows[name]) == value, f"{name}: table {rows[name]!r}, config {value!r}"


def test_comments_and_their_continuations_are_descriptions():
    hook = load_hook()
    options = {option.key: option for option in hook.parse_options((ROOT / "conf/vision/default.yaml").read_text())}
    assert options["data.short_side"].description.startswith("rescale each photo")
    steps = options["network.wake_relaxation_steps"].description
    assert "explain the image away" in steps and "the one recognition always uses" in steps
    assert options["network.wake_relaxation_rate"].description == "the rate of those steps, in (0, 1]"
    assert options["name"].description == ""  # the file's header comment is not the first key's


def test_comment_lines_above_a_key_describe_it():
    hook = load_hook()
    options = {option.key: option for option in hook.parse_options((ROOT / "conf/train.yaml").read_text())}
    assert options["torch_threads"].description.startswith("torch CPU threads for this job")
    assert options["defaults: phase"].default == "all"


def test_an_unknown_file_is_a_clear_error(tmp_path):
    hook = load_hook()
    with pytest.raises(hook.OptionsError, match="no config file conf/where/nope.yaml"):
        hook.replace_markers("text\n<!-- options: conf/where/nope.yaml -->\n", ROOT)


def test_a_marker_becomes_a_table(tmp_path):
    hook = load_hook()
    (tmp_path / "c.yaml").write_text("# header\na: 1  # one | two\nb:\n  c: [1, 2]\n  d: x   # dee\n       # more\n")
    page = hook.replace_markers("before\n<!-- options: c.yaml prefix=p -->\nafter\n", tmp_path)
    assert "| `p.a` | `1` | one \\| two |" in page
    assert "| `p.b.c` | `[1, 2]` |  |" in page
    assert "| `p.b.d` | `x` | dee more |" in page
    assert page.startswith("before\n") and page.endswith("after\n")
