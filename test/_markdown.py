"""Markdown tables by structure, for the tests that pin figures printed in README.md and docs/:
a table is a header row, a separator row and body rows of ``|``-separated cells."""
from __future__ import annotations

import re

NUMBER = re.compile(r'[+-]?\d+\.\d+')


def tables(text: str) -> list[tuple[list[str], list[list[str]]]]:
    """Every table of ``text``: (header cells, body rows of cells), cells stripped."""
    out, lines = [], text.splitlines()
    i = 0
    while i + 1 < len(lines):
        if lines[i].startswith('|') and re.fullmatch(r'\|(\s*:?-+:?\s*\|)+', lines[i + 1].strip()):
            header, rows, i = _cells(lines[i]), [], i + 2
            while i < len(lines) and lines[i].startswith('|'):
                rows.append(_cells(lines[i]))
                i += 1
            out.append((header, rows))
        else:
            i += 1
    return out


def table(text: str, header_start: list[str]) -> list[dict[str, str]]:
    """The body of the one table whose header begins with ``header_start``, rows as
    {header: cell}; AssertionError unless exactly one table has that header."""
    found = [(h, rows) for h, rows in tables(text) if h[:len(header_start)] == header_start]
    assert len(found) == 1, f'{len(found)} tables with header {header_start}'
    h, rows = found[0]
    for r in rows:
        assert len(r) == len(h), f'row {r} has {len(r)} cells for {len(h)} columns'
    return [dict(zip(h, r)) for r in rows]


def numbers(cell: str) -> list[str]:
    """The decimal numbers of a cell, as printed (``0.3292 (+0.011 / 0.329)`` -> three)."""
    return NUMBER.findall(cell)


def _cells(line: str) -> list[str]:
    # a `|` escaped as `\|` (inside code) stays in its cell
    parts = re.split(r'(?<!\\)\|', line.strip())
    return [p.strip() for p in parts[1:-1]]
