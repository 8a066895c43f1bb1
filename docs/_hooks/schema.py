"""MkDocs hook: the case-file reference page holds the output of ``ibfsi schema``.

``docs/reference/schema.md`` carries the marker below; at build time it is replaced by
``ibfsi.io.schema.describe()`` (what ``ibfsi schema`` prints), so the page never goes stale.
Pipes inside a table cell (outside code spans) are escaped so the tables keep their columns.
"""

from __future__ import annotations

MARKER = "<!-- ibfsi schema -->"
PAGE = "reference/schema.md"


def _escape_cell(cell: str) -> str:
    parts = cell.split("`")
    return "`".join(p.replace("|", "\\|") if i % 2 == 0 else p for i, p in enumerate(parts))


def _escape_row(line: str) -> str:
    if not (line.startswith("| `") and line.endswith(" |")):
        return line
    cells = line[2:-2].split(" | ")
    if len(cells) != 5:   # describe()'s rows: key, type, default, unit, meaning
        return line
    return "| " + " | ".join(_escape_cell(c) for c in cells) + " |"


def schema_markdown() -> str:
    from ibfsi.io.schema import describe

    return "\n".join(_escape_row(line) for line in describe().split("\n"))


def on_page_markdown(markdown, page, config, files, **kwargs):
    if page.file.src_uri == PAGE and MARKER in markdown:
        return markdown.replace(MARKER, schema_markdown())
    return markdown
