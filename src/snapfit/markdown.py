"""Markdown pipe tables: one writer for the benchmark and the closed-loop tables."""

from __future__ import annotations

from collections.abc import Iterable, Sequence


def table_lines(cols: Sequence[str], rows: Iterable[Sequence[str]]) -> list[str]:
    """Header, rule and one line per row; a cell's ``|`` and newlines are escaped."""
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for row in rows:
        cells = [str(c).replace("|", "\\|").replace("\n", " ") for c in row]
        lines.append("| " + " | ".join(cells) + " |")
    return lines
