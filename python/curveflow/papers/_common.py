"""What the paper modules share: the printer that puts our rows beside the printed ones.

A paper module says which of its columns are keys (``n``, ``dt``, ``time``: copied, not compared) and how a
cell is written; :func:`format_comparison` does the rest, one block per value column with the paper's value,
ours and the ratio ours/paper.

>>> as_float(3), as_float(None), as_float("crash"), ratio(2.0, 4.0), ratio(1.0, 0.0)
(3.0, None, None, '0.5', '')
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from curveflow.papers.balazovjech_mikula_2011_data import PrintedTable

__all__ = ["WIDTH", "as_float", "format_comparison", "keys_before", "matching_row", "ratio"]

WIDTH = 16
"""Width of every printed cell."""

IsKey = Callable[[str], bool]
"""Whether a column is a key column (copied from the run, not compared)."""
FormatCell = Callable[[object, str], str]
"""How one cell of a column is written."""


def as_float(value: object) -> float | None:
    """A number cell as a float; ``None`` for an empty cell or a non-number (a word, a crash)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return None


def ratio(ours: object, paper: object) -> str:
    """``ours/paper`` with 8 significant digits; empty where either is not a number or the paper's is 0."""
    a, b = as_float(ours), as_float(paper)
    return "" if a is None or not b else f"{a / b:.8g}"


def matching_row(printed: PrintedTable, ours: Sequence[object]) -> tuple[object, ...]:
    """The printed row with the same first key (compared to 1e-6 relative: a printed key may be rounded)."""
    key = as_float(ours[0])
    for row in printed.rows:
        paper_key = as_float(row[0])
        if key is not None and paper_key is not None and math.isclose(paper_key, key, rel_tol=1e-6):
            return row
    raise KeyError(f"Table {printed.number} has no row with {printed.columns[0]} = {ours[0]}")


def keys_before(columns: Sequence[str], c: int, is_key: IsKey) -> list[int]:
    """The run of key columns ending nearest before column ``c`` (``n, dt``; or that block's own dt)."""
    last = max(k for k in range(c) if is_key(columns[k]))
    first = last
    while first > 0 and is_key(columns[first - 1]):
        first -= 1
    return list(range(first, last + 1))


def format_comparison(
    printed: PrintedTable,
    ours_rows: Sequence[Sequence[object]],
    *,
    is_key: IsKey,
    format_cell: FormatCell,
) -> str:
    """Our rows of a table beside the printed ones: one block per value column (an EOC column joins the
    block of the error before it), each with the paper's value, ours and the ratio ours/paper."""
    lines = [f"Table {printed.number}. {printed.caption}"]
    columns = printed.columns
    blocks: list[list[int]] = []
    for c, column in enumerate(columns):
        if is_key(column):
            continue
        if column.endswith("_eoc") and blocks and blocks[-1][-1] == c - 1:
            blocks[-1].append(c)
        else:
            blocks.append([c])
    for block in blocks:
        own_keys = keys_before(columns, block[0], is_key)
        header = [columns[k] for k in own_keys]
        for c in block:
            header += ["paper EOC" if columns[c].endswith("_eoc") else "paper", "ours", "ours/paper"]
        lines += ["", " | ".join(columns[c] for c in block), "  ".join(h.rjust(WIDTH) for h in header)]
        for ours in ours_rows:
            paper = matching_row(printed, ours)
            cells = [format_cell(ours[k], columns[k]) for k in own_keys]
            for c in block:
                cells += [format_cell(paper[c], columns[c]), format_cell(ours[c], columns[c])]
                cells.append(ratio(ours[c], paper[c]))
            lines.append("  ".join(cell.rjust(WIDTH) for cell in cells))
    return "\n".join(lines)
