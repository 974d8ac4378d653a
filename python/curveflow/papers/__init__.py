"""Reproductions of the papers' tables and figures, one module per paper.

:data:`PAPERS` maps a paper's name to its module, imported on first use so that ``import curveflow`` does
not pay for it. A paper module provides ``TABLES`` (the printed tables, keyed by number),
``compute(number, *, full=True)`` (our rows of one table) and ``format_table(number, rows)`` (ours beside
the printed values); a paper with figures also ``FIGURES`` (keyed by number) and
``write_figure(number, folder)`` (draws one into a PNG file). Adding a paper is one line in ``_MODULES``.

>>> sorted(PAPERS)[0]
'balazovjech-mikula-2011'
>>> reproduce("balazovjech-mikula-2011", "4.99")  # doctest: +ELLIPSIS
Traceback (most recent call last):
    ...
curveflow.errors.InvalidParameterError: unknown table '4.99' of 'balazovjech-mikula-2011': choose one of ...
"""

from __future__ import annotations

import concurrent.futures
import importlib
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from types import ModuleType

from curveflow import _checks
from curveflow.errors import InvalidParameterError, OutputError

__all__ = ["DURATIONS", "MEASURED", "PAPERS", "durations", "figures", "reproduce"]

_MODULES: dict[str, str] = {
    "balazovjech-mikula-2011": "curveflow.papers.balazovjech_mikula_2011",
    "mikula-sevcovic-2005": "curveflow.papers.mikula_sevcovic_2005",
}
"""Each paper's name and the module that reproduces its tables."""


Seconds = tuple[float, float]
"""The shortest and the longest of the measured durations of one table, in seconds."""

MEASURED = "2026-12-21, on the 2-core development machine shared with other builds"
"""When and where :data:`DURATIONS` were measured (``tools/time_reproductions.py`` measures them again)."""

DURATIONS: dict[str, dict[str, tuple[Seconds, Seconds]]] = {
    "balazovjech-mikula-2011": {
        **{f"4.{k}": ((0.0, 0.2), (0.0, 0.2)) for k in range(1, 12)},
        "4.12": ((1.0, 1.6), (1.0, 3.0)),
        "4.13": ((0.0, 0.2), (0.0, 0.2)),
        "4.14": ((6.2, 10.1), (74.0, 182.3)),
    },
    "mikula-sevcovic-2005": {
        "5.1": ((0.0, 0.1), (68.6, 85.6)),
        "5.2": ((0.0, 0.1), (8.8, 17.1)),
        "5.3": ((0.0, 0.1), (11.6, 27.3)),
        "5.4": ((0.4, 1.6), (232.0, 502.8)),
    },
}
"""How long ``curveflow reproduce`` takes for each table of each paper, ``(--fast, full)``, each
the range of the measurements of :data:`MEASURED`: the same table took twice as long when the
machine's two cores were shared, which is why they are ranges; ``curveflow reproduce --help`` lists them."""


def _seconds(span: Seconds) -> str:
    low, high = span
    if high < 120:
        return f"{low:.2g}–{high:.2g} s"
    return f"{low / 60:.1f}–{high / 60:.1f} min"


def durations(paper: str) -> str:
    """One line for ``paper``: its tables and those that take a second or more, with their ranges.

    >>> durations("mikula-sevcovic-2005")  # doctest: +ELLIPSIS
    'Tables 5.1–5.4; 5.1: 69–86 s, 5.2: 8.8–17 s, 5.3: 12–27 s, 5.4: 3.9–8.4 min; --fast: ... 5.4: 0.4–1.6 s'
    """
    tables = DURATIONS[paper]
    numbers = list(tables)
    slow = [f"{n}: {_seconds(tables[n][1])}" for n in numbers if tables[n][1][1] >= 1]
    fast = [f"{n}: {_seconds(tables[n][0])}" for n in numbers if tables[n][0][1] >= 1]
    line = f"Tables {numbers[0]}–{numbers[-1]}; {', '.join(slow)}"
    others = "the others under a second" if len(slow) < len(numbers) else ""
    line += f", {others}" if others else ""
    return f"{line}; --fast: every table under a second{', but ' + ', '.join(fast) if fast else ''}"


class _LazyModules(Mapping[str, ModuleType]):
    """A read-only mapping from paper names to modules, importing each module when it is first looked up."""

    def __init__(self, modules: Mapping[str, str]) -> None:
        self._modules = modules

    def __getitem__(self, name: str) -> ModuleType:
        return importlib.import_module(self._modules[name])

    def __iter__(self) -> Iterator[str]:
        return iter(self._modules)

    def __len__(self) -> int:
        return len(self._modules)

    def __repr__(self) -> str:
        return f"PAPERS({', '.join(self._modules)})"


PAPERS: Mapping[str, ModuleType] = _LazyModules(_MODULES)
"""The paper modules by name."""


def reproduce(
    paper: str,
    table: str | None = None,
    *,
    full: bool = True,
    progress: Callable[[str], object] | None = None,
    workers: int = 1,
) -> str:
    """Recomputes one table of ``paper`` (all of them when ``table`` is ``None``) and returns the printed
    comparison: ours beside the paper's values with the ratio ours/paper.

    ``workers > 1`` computes the tables side by side in that many processes (processes, not
    threads: a table runs many short runs, and each holds the interpreter lock between them); the
    text is the same, but for the CPU seconds that Table 4.14 prints.

    ``full=False`` is the quick version: paper 1 skips the rows that take minutes (the fine semi-implicit
    runs of Table 4.14), paper 2 solves its systems directly instead of by the paper's Gauss–Seidel
    iterations. ``progress`` is called with ``"Table N"`` as each table starts (the command's
    progress bar).

    Raises
    ------
    InvalidParameterError
        For an unknown paper or table; the message lists the valid ones.
    """
    module = _paper(paper)
    tables: Mapping[str, object] = module.TABLES
    if table is not None and table not in tables:
        valid = ", ".join(tables)
        raise InvalidParameterError(f"unknown table {table!r} of {paper!r}: choose one of {valid}")
    numbers = list(tables) if table is None else [table]
    workers = _checks.count("workers", workers)
    if workers == 1 or len(numbers) == 1:
        texts = []
        for number in numbers:
            if progress is not None:
                progress(f"Table {number}")
            texts.append(_table_text(paper, number, full))
        return "\n\n".join(texts)
    with concurrent.futures.ProcessPoolExecutor(min(workers, len(numbers))) as pool:
        futures = {pool.submit(_table_text, paper, number, full): number for number in numbers}
        for done in concurrent.futures.as_completed(futures):
            if progress is not None:
                progress(f"Table {futures[done]} done")
        return "\n\n".join(future.result() for future in futures)


def _table_text(paper: str, number: str, full: bool) -> str:
    """One table recomputed and printed beside the paper's (module-level, for the processes)."""
    module = _paper(paper)
    return str(module.format_table(number, module.compute(number, full=full)))


def figures(
    paper: str,
    figure: str | None = None,
    *,
    out: str | Path = ".",
    progress: Callable[[str], object] | None = None,
) -> list[Path]:
    """Regenerates one figure of ``paper`` (all of them when ``figure`` is ``None``) as PNG files in the
    folder ``out`` (created if needed); returns their paths. ``progress`` is called with
    ``"Figure N"`` as each figure starts.

    Raises
    ------
    InvalidParameterError
        For an unknown paper or figure, a paper without figures, or a folder that cannot be written.
    OutputError
        For a figure that cannot be written (a full disk), with the figures written before it.
    """
    module = _paper(paper)
    numbers: Mapping[str, object] = getattr(module, "FIGURES", {})
    if not numbers:
        with_figures = ", ".join(name for name in PAPERS if getattr(PAPERS[name], "FIGURES", None))
        raise InvalidParameterError(
            f"{paper!r} has no figures to regenerate (papers with figures: {with_figures})"
        )
    if figure is not None and figure not in numbers:
        raise InvalidParameterError(
            f"unknown figure {figure!r} of {paper!r}: choose one of {', '.join(numbers)}"
        )
    folder = Path(out)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InvalidParameterError(f"cannot write the figures to {folder}: {err.strerror or err}") from None
    written: list[Path] = []
    for number in list(numbers) if figure is None else [figure]:
        if progress is not None:
            progress(f"Figure {number}")
        try:
            written.append(module.write_figure(number, folder))
        except OutputError as err:
            raise OutputError(err.failures, written) from None
    return written


def _paper(paper: str) -> ModuleType:
    if paper not in PAPERS:
        raise InvalidParameterError(f"unknown paper {paper!r}: choose one of {', '.join(PAPERS)}")
    return PAPERS[paper]
