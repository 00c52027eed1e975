"""Markdown table cells and rows for report.md."""
from __future__ import annotations


def md_cell(value) -> str:
    """A Markdown table cell: pipes escaped and line breaks flattened, so no cell is lost."""
    return str(value).replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ")


def md_row(*cells) -> str:
    return "| " + " | ".join(md_cell(c) for c in cells) + " |"
