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

import importlib
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from types import ModuleType

from curveflow.errors import InvalidParameterError, OutputError

__all__ = ["PAPERS", "figures", "reproduce"]

_MODULES: dict[str, str] = {
    "balazovjech-mikula-2011": "curveflow.papers.balazovjech_mikula_2011",
    "mikula-sevcovic-2005": "curveflow.papers.mikula_sevcovic_2005",
}
"""Each paper's name and the module that reproduces its tables."""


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
) -> str:
    """Recomputes one table of ``paper`` (all of them when ``table`` is ``None``) and returns the printed
    comparison: ours beside the paper's values with the ratio ours/paper.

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
    texts = []
    for number in list(tables) if table is None else [table]:
        if progress is not None:
            progress(f"Table {number}")
        texts.append(module.format_table(number, module.compute(number, full=full)))
    return "\n\n".join(texts)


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
