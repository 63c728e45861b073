"""MkDocs hook: option tables generated from the Hydra config files, so the docs cannot drift from them.

A page line such as::

    <!-- options: conf/where/default.yaml prefix=where -->

is replaced by a Markdown table of every key of that YAML file: its dotted key path (after ``prefix``, the
name the key has on the command line, e.g. ``where.orange.radius``), its default value as the file writes it,
and its description: the comment lines directly above the key at its own indentation, then the line's
trailing ``# comment``, continued by the comment-only lines below it that are indented further than both
this key and the next one. The comment block at the top of a file describes the file, not its first key,
and is left out.

The files are simple block YAML (mappings, block lists, flow lists and scalars on one line, trailing
comments), so they are read line by line: a YAML loader would drop the comments. Hydra's ``defaults`` list
at the top level gives one row per entry: the config group (or included config) and the option it defaults
to (the ``prefix`` does not apply to them). A marker naming a file that does not exist fails the build with a
clear error.

The MkDocs hook ``docs/hooks/includes.py`` applies it to every page.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

MARKER = re.compile(r"^[ \t]*<!--\s*options:\s*(?P<path>\S+)(?:\s+prefix=(?P<prefix>\S+))?\s*-->[ \t]*$", re.MULTILINE)
KEY = re.compile(r"^(?P<indent> *)(?P<item>- +)?(?P<key>[^\s#'\"][^#]*?):(?:[ \t]+(?P<rest>.*))?$")
ITEM = re.compile(r"^(?P<indent> *)- +(?P<rest>.*)$")
SECTION = "*(section)*"
INCLUDED = "*(included)*"


class OptionsError(Exception):
    """A marker names a file that cannot be read, or a line of it that cannot be parsed."""


@dataclass
class Option:
    """One row of an option table: the dotted key, its default as written in the file, its description."""

    key: str
    default: str
    description: str
    section: bool = False


def split_comment(text: str) -> tuple[str, str]:
    """Split ``value  # comment`` into the value and the comment; a ``#`` inside quotes is not a comment."""
    quote = ""
    for index, char in enumerate(text):
        if quote:
            if char == quote:
                quote = ""
        elif char in "'\"":
            quote = char
        elif char == "#" and (index == 0 or text[index - 1] in " \t"):
            return text[:index].rstrip(), text[index + 1 :].strip()
    return text.rstrip(), ""


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip(" "))


def _is_comment(line: str) -> bool:
    return line.lstrip().startswith("#")


def _next_key_indent(lines: list[str], start: int) -> int:
    """The indentation of the first line from ``start`` on that is neither blank nor a comment (-1: none)."""
    for line in lines[start:]:
        if line.strip() and not _is_comment(line):
            return _indent(line)
    return -1


def parse_options(text: str, prefix: str = "") -> list[Option]:
    """Every key of a block-YAML text, in file order, as :class:`Option` rows (see the module docstring)."""
    lines = text.splitlines()
    options: list[Option] = []
    stack: list[tuple[int, str]] = []  # (indent, key) of the mappings enclosing the current line
    leading: tuple[int, list[str]] = (-1, [])  # comment lines directly above the next line, and their indent
    continued: tuple[Option, int] | None = None  # the row whose comment the next comment lines may continue
    owner: tuple[Option, int, list[str]] | None = None  # a key whose value may be a block list: row, indent, items
    seen_key = False
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            leading, continued = (-1, []), None
            continue
        indent = _indent(line)
        if _is_comment(line):
            comment = line.strip()[1:].strip()
            if not seen_key:
                continue  # the file's header describes the file
            if continued and indent > continued[1] and indent > _next_key_indent(lines, number):
                continued[0].description = f"{continued[0].description} {comment}".strip()
            else:
                continued = None
                leading = (indent, [*leading[1], comment]) if leading[0] == indent else (indent, [comment])
            continue
        seen_key = True
        above = leading[1] if leading[0] == indent else []
        leading = (-1, [])
        item = ITEM.match(line)
        if item and owner and indent >= owner[1]:
            value, comment = split_comment(item.group("rest"))
            description = " ".join([*above, comment]).strip()
            row, owner_indent, items = owner
            if row.key == "defaults" and owner_indent == 0:
                row.description = row.description or "Hydra's defaults list: the config groups and their options"
                options.append(_defaults_entry(value, description))
                continued = (options[-1], indent)
            else:
                items.append(value)
                row.default, row.section = "[" + ", ".join(items) + "]", False
                if description:
                    row.description = f"{row.description} ({value}: {description})".strip()
                continued = None
            continue
        match = KEY.match(line)
        if not match or match.group("item"):
            raise OptionsError(f"line {number}: cannot read {line.strip()!r} (expected 'key: value')")
        while stack and stack[-1][0] >= indent:
            stack.pop()
        key = match.group("key").strip()
        value, comment = split_comment(match.group("rest") or "")
        top_defaults = key == "defaults" and not stack  # Hydra's list, not a key under the prefix
        path = key if top_defaults else ".".join(part for part in [prefix, *(k for _, k in stack), key] if part)
        description = " ".join([*above, comment]).strip()
        options.append(Option(path, value or SECTION, description, section=not value))
        owner = None if value else (options[-1], indent, [])
        if not value:
            stack.append((indent, key))
        continued = (options[-1], indent)
    return options


def _defaults_entry(entry: str, comment: str) -> Option:
    """One entry of Hydra's defaults list: ``group: option`` (``optional``/``override`` kept) or a config name."""
    if ":" in entry:
        group, option = (part.strip() for part in entry.split(":", 1))
        return Option(f"defaults: {group}", option, comment)
    return Option(f"defaults: {entry}", INCLUDED, comment)


def _cell(text: str) -> str:
    return text.replace("\\", "\\\\").replace("|", "\\|").replace("<", "&lt;").replace(">", "&gt;")


def _code(text: str) -> str:
    return "`" + text.replace("|", "\\|") + "`"


def markdown_table(options: list[Option]) -> str:
    """The rows as a Markdown table with the columns key, default and description."""
    rows = ["| key | default | description |", "|---|---|---|"]
    for option in options:
        default = option.default if option.default in (SECTION, INCLUDED) else _code(option.default)
        rows.append(f"| {_code(option.key)} | {default} | {_cell(option.description)} |")
    return "\n".join(rows)


def options_table(path: str | Path, prefix: str = "", root: str | Path = ".") -> str:
    """The Markdown table of every key of the YAML file ``path`` (relative to ``root``), keys after ``prefix``."""
    file = Path(root) / path
    if not file.is_file():
        raise OptionsError(f"options marker: no config file {path} (looked for {file})")
    try:
        return markdown_table(parse_options(file.read_text(encoding="utf-8"), prefix))
    except OptionsError as error:
        raise OptionsError(f"options marker: {path}, {error}") from None


def replace_markers(markdown: str, root: str | Path) -> str:
    """Replace every options marker line of a page by its table (with a line saying where it comes from)."""

    def table(match: re.Match[str]) -> str:
        path, prefix = match.group("path"), match.group("prefix") or ""
        note = f"*Generated from `{path}` when the docs are built.*"
        return f"{options_table(path, prefix, root)}\n\n{note}"

    return MARKER.sub(table, markdown)
