"""MkDocs hook: what a page includes from the repository: results from recorded runs, option tables, the changelog.

Option tables come from the config files (``docs/hooks/options.py``); results from the recorded bench runs
in ``bench/records/``.

A page line such as::

    <!-- record: main_job columns=scene:unseen scene,docked:docked,shortcut row.scene -->

is replaced by a Markdown table of the rows of ``bench/records/main_job.json`` (written by
``python bench/record.py main_job -- python bench/main_job.py``), then one line naming the record: its
command, commit, host and date. Inside a marker, after the record's name:

- ``columns=key[:header[:format]],...``: the columns, in order (default: every key of the selected rows).
  A key may be dotted (``fields.localised``) to reach into a nested figure. The format is ``pct`` (a share
  as a percentage, one decimal), ``of1000`` (a share as a count of 1000) or a Python format spec (``.2f``);
  without one a figure is shown as recorded;
- ``row.KEY=VALUE``: only the rows whose ``KEY`` is ``VALUE`` (compared as text); ``row.KEY``: only the
  rows that have ``KEY``; ``no.KEY``: only the rows without it. Several filters must all hold.

Headers with spaces need the marker's word quoted: ``"columns=success:docked of 1000:of1000"``.

An inline ``<!-- value: main_job row.run=quiet total_seconds -->`` is replaced by one figure: the named
field (``field:format`` takes a format as above) of the single row the filters select. A marker whose
record is missing, selects no row (or, for a value, more than one) or names a field no selected row has
fails the build with one error naming the page and marker, so a page cannot show a figure no run recorded.

A line ``<!-- changelog: CHANGELOG.md -->`` (on ``docs/changelog.md``) is replaced by that file, its links to
``docs/...`` pages made relative to the docs, so the changelog has one copy. A marker naming a file that does
not exist fails the build.

The README is not built by MkDocs, so it keeps each expansion between its marker and ``<!-- end -->``;
``python docs/hooks/includes.py --readme`` refreshes those in place, and a test checks the README is current.

Registered in ``mkdocs.yml`` with ``hooks: [docs/hooks/includes.py]``.
"""

from __future__ import annotations

import argparse
import json
import re
import shlex
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
RECORDS = "bench/records"
CHANGELOG = re.compile(r"^[ \t]*<!--\s*changelog:\s*(?P<path>\S+)\s*-->[ \t]*$", re.MULTILINE)
DOCS_LINK = re.compile(r"\]\(docs/")
MARKER = re.compile(r"(?<!`)<!--\s*(?P<kind>record|value):\s*(?P<spec>[^>]*?)\s*-->")
# In the README each marker is followed by its expansion and an end marker.
EXPANDED = re.compile(
    r"(?P<marker><!--\s*(?P<kind>record|value):\s*(?P<spec>[^>]*?)\s*-->)(?P<body>.*?)<!-- end -->", re.DOTALL
)


class RecordError(Exception):
    """A marker names a record (or changelog) that is missing or unreadable, or rows or fields it does not have."""


def load_record(name: str, root: str | Path = ROOT) -> dict:
    """The record ``bench/records/<name>.json`` under ``root``, checked to have rows."""
    path = Path(root) / RECORDS / f"{name}.json"
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RecordError(
            f"no record {RECORDS}/{name}.json: record it with python bench/record.py {name} -- <the bench's command>"
        ) from None
    except (OSError, ValueError) as error:
        raise RecordError(f"record {RECORDS}/{name}.json cannot be read: {error}") from None
    if not isinstance(record, dict) or not isinstance(record.get("rows"), list) or not record["rows"]:
        raise RecordError(f"record {RECORDS}/{name}.json has no rows")
    return record


Column = tuple[str, str, str]  # key, header, format


def parse_spec(spec: str) -> tuple[str, list[Column], dict[str, Any], list[str]]:
    """A marker's text as (record name, [(key, header, format)] columns, {key: wanted} filters, bare words)."""
    words = shlex.split(spec)
    if not words:
        raise RecordError("a marker without a record name")
    name, columns, filters, bare = words[0], [], {}, []
    for word in words[1:]:
        if word.startswith("columns="):
            for column in word.removeprefix("columns=").split(","):
                key, _, rest = column.partition(":")
                header, _, form = rest.partition(":")
                columns.append((key, header or key, form))
        elif word.startswith("row."):
            key, equals, value = word.removeprefix("row.").partition("=")
            filters[key] = value if equals else None
        elif word.startswith("no."):
            filters[word.removeprefix("no.")] = ABSENT
        else:
            bare.append(word)
    return name, columns, filters, bare


MISSING = object()  # a row without the key
ABSENT = object()  # the filter no.KEY


def lookup(row: dict, key: str) -> Any:
    """The figure at a dotted ``key`` of a row (``fields.localised``), or :data:`MISSING`."""
    value: Any = row
    for part in key.split("."):
        if not isinstance(value, dict) or part not in value:
            return MISSING
        value = value[part]
    return value


def select(rows: list[dict], filters: dict[str, Any]) -> list[dict]:
    """The rows that meet every filter: ``KEY=VALUE`` by text, ``KEY`` alone by presence, ``no.KEY`` by absence."""

    def meets(row: dict, key: str, wanted: Any) -> bool:
        value = lookup(row, key)
        if wanted is ABSENT:
            return value is MISSING
        return value is not MISSING and (wanted is None or cell(value) == wanted)

    return [row for row in rows if all(meets(row, key, wanted) for key, wanted in filters.items())]


def cell(value: Any, form: str = "") -> str:
    """One table cell: numbers as recorded or in ``form``, lists joined, ``None`` as n/a, pipes escaped."""
    if form and isinstance(value, int | float) and not isinstance(value, bool):
        if form == "pct":
            return f"{100 * value:.1f}%"
        if form == "of1000":
            return str(round(1000 * value))
        try:
            return format(value, form)
        except ValueError:
            raise RecordError(f"format {form!r}: expected pct, of1000 or a Python format spec such as .2f") from None
    if value is MISSING:
        text = ""
    elif value is None:
        text = "n/a"
    elif isinstance(value, bool):
        text = "yes" if value else "no"
    elif isinstance(value, list | tuple):
        text = ", ".join(cell(item) for item in value)
    elif isinstance(value, dict):
        text = ", ".join(f"{key} {cell(item)}" for key, item in value.items())
    else:
        text = str(value)
    return text.replace("|", "\\|")


def provenance(record: dict) -> str:
    """One line naming the run: its record file, command, commit, host and date."""
    host = record.get("host", {})
    simd = "/".join(host.get("simd", [])) or "no SIMD flags read"
    dirty = ", with uncommitted changes" if record.get("dirty") else ""
    return (
        f"*Record `{RECORDS}/{record['name']}.json`: `{record.get('command', '?')}` at "
        f"`{str(record.get('commit', '?'))[:7]}`{dirty}, {host.get('cpu', '?')} ({simd}), "
        f"{host.get('cores', '?')} cores, load {host.get('load_before', '?')}, {record.get('date', '?')[:10]}.*"
    )


def record_table(spec: str, root: str | Path = ROOT) -> str:
    """The Markdown table (and provenance line) of a ``record:`` marker's text."""
    name, columns, filters, bare = parse_spec(spec)
    if bare:
        raise RecordError(f"record {name}: unknown words {bare} (expected columns=... or row.KEY=VALUE)")
    record = load_record(name, root)
    rows = select(record["rows"], filters)
    if not rows:
        raise RecordError(f"record {name}: no row has {filters}")
    if not columns:
        keys = list(dict.fromkeys(key for row in rows for key in row if key not in filters))
        columns = [(key, key, "") for key in keys]
    for key, _, _ in columns:
        if all(lookup(row, key) is MISSING for row in rows):
            raise RecordError(
                f"record {name}: no selected row has the field {key!r} "
                f"(fields: {sorted({k for row in rows for k in row})})"
            )
    lines = ["| " + " | ".join(header for _, header, _ in columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(lookup(row, key), form) for key, _, form in columns) + " |" for row in rows]
    return "\n".join(lines) + "\n\n" + provenance(record)


def record_value(spec: str, root: str | Path = ROOT) -> str:
    """The one figure a ``value:`` marker names: ``<record> [row.KEY=VALUE ...] <field>``."""
    name, columns, filters, bare = parse_spec(spec)
    if columns or len(bare) != 1:
        raise RecordError(f"value marker {spec!r}: expected '<record> [row.KEY=VALUE ...] <field>'")
    key, _, form = bare[0].partition(":")
    rows = [row for row in select(load_record(name, root)["rows"], filters) if lookup(row, key) is not MISSING]
    if len(rows) != 1:
        raise RecordError(
            f"value marker {spec!r}: {len(rows)} rows of record {name} have {key!r} with {filters} (need exactly one)"
        )
    return cell(lookup(rows[0], key), form)


def render(kind: str, spec: str, root: str | Path = ROOT) -> str:
    """A marker's expansion: a table for ``record``, one figure for ``value``."""
    return record_table(spec, root) if kind == "record" else record_value(spec, root)


FENCE = re.compile(r"^[ \t]*(```|~~~)")


def replace_markers(markdown: str, root: str | Path = ROOT) -> str:
    """Every marker of a docs page replaced by its expansion, except in code (fenced blocks, backticks)."""
    parts, prose, fenced = [], [], False

    def flush() -> None:
        parts.append(MARKER.sub(lambda match: render(match["kind"], match["spec"], root), "".join(prose)))
        prose.clear()

    for line in markdown.splitlines(keepends=True):
        if FENCE.match(line):
            if not fenced:
                flush()
            fenced = not fenced
        (parts if fenced or FENCE.match(line) else prose).append(line)
    flush()
    return "".join(parts)


def include_changelog(markdown: str, root: str | Path = ROOT) -> str:
    """Replace each changelog marker by the named file, with ``](docs/...)`` links made docs-relative."""

    def content(match: re.Match[str]) -> str:
        file = Path(root) / match.group("path")
        if not file.is_file():
            raise RecordError(f"changelog marker: no file {match.group('path')} (looked for {file})")
        return DOCS_LINK.sub("](", file.read_text(encoding="utf-8"))

    return CHANGELOG.sub(content, markdown)


def refresh_expanded(text: str, root: str | Path = ROOT) -> str:
    """A README's expansions (between each marker and ``<!-- end -->``) regenerated from the records."""

    def expand(match: re.Match[str]) -> str:
        body = render(match["kind"], match["spec"], root)
        if match["kind"] == "record":
            body = f"\n{body}\n"
        return f"{match['marker']}{body}<!-- end -->"

    return EXPANDED.sub(expand, text)


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """MkDocs event: include the changelog, the option tables and the records (a bad marker fails the build)."""
    from mkdocs.exceptions import PluginError

    options = _options_hook()
    root = Path(config["config_file_path"]).parent
    try:
        return replace_markers(options.replace_markers(include_changelog(markdown, root), root), root)
    except (RecordError, options.OptionsError) as error:
        raise PluginError(f"{page.file.src_path}: {error}") from None


def _options_hook() -> Any:
    """``docs/hooks/options.py``, loaded by its path (MkDocs loads hooks as files, not as a package)."""
    import importlib.util
    import sys

    name = "dockbot_docs_options"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, Path(__file__).with_name("options.py"))
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module  # dataclasses look their module up while the class is made
        spec.loader.exec_module(module)
    return sys.modules[name]


def main() -> None:
    """``--readme [FILE]``: refresh the expansions of FILE (the README) from the records, in place."""
    parser = argparse.ArgumentParser(description="Refresh a Markdown file's record expansions in place.")
    parser.add_argument("--readme", type=Path, nargs="?", const=ROOT / "README.md", default=ROOT / "README.md",
                        help="the file (default: README.md)")  # fmt: skip
    args = parser.parse_args()
    text = args.readme.read_text(encoding="utf-8")
    try:
        fresh = refresh_expanded(text)
    except RecordError as error:
        raise SystemExit(f"error: {args.readme}: {error}") from None
    if fresh != text:
        args.readme.write_text(fresh, encoding="utf-8")
    print(f"{args.readme}: {'refreshed' if fresh != text else 'already current'}")


if __name__ == "__main__":
    main()
