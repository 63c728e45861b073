"""MkDocs hook: the docs' changelog page is the repository's CHANGELOG.md, so there is one copy of it.

``docs/changelog.md`` holds a marker line ``<!-- changelog: CHANGELOG.md -->``; this hook replaces it with
that file (relative to ``mkdocs.yml``), its links to ``docs/...`` pages rewritten to be relative to the
docs, as they must be inside the site. A marker naming a file that does not exist fails the build.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

MARKER = re.compile(r"^[ \t]*<!--\s*changelog:\s*(?P<path>\S+)\s*-->[ \t]*$", re.MULTILINE)
DOCS_LINK = re.compile(r"\]\(docs/")


def include_changelog(markdown: str, root: str | Path) -> str:
    """Replace each changelog marker by the named file, with ``](docs/...)`` links made docs-relative."""

    def content(match: re.Match[str]) -> str:
        file = Path(root) / match.group("path")
        if not file.is_file():
            raise FileNotFoundError(f"changelog marker: no file {match.group('path')} (looked for {file})")
        return DOCS_LINK.sub("](", file.read_text(encoding="utf-8"))

    return MARKER.sub(content, markdown)


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """MkDocs event: include CHANGELOG.md where a page asks for it; a missing file stops the build."""
    from mkdocs.exceptions import PluginError

    try:
        return include_changelog(markdown, Path(config["config_file_path"]).parent)
    except FileNotFoundError as error:
        raise PluginError(f"{page.file.src_path}: {error}") from None
