"""Measures how long ``curveflow reproduce`` takes for every table, quick and full, and prints the
seconds in the shape of :data:`curveflow.papers.DURATIONS`, to widen its ranges with.

Every table, quick and full, takes 7 to 14 minutes on the 2-core development machine::

    .venv/bin/python tools/time_reproductions.py [PAPER]
"""

from __future__ import annotations

import sys
import time

from curveflow import papers


def main(names: list[str]) -> None:
    for paper in names or list(papers.PAPERS):
        print(f"{paper!r}: {{")
        for number in papers.PAPERS[paper].TABLES:
            seconds = []
            for full in (False, True):
                start = time.perf_counter()
                papers.reproduce(paper, number, full=full)
                seconds.append(round(time.perf_counter() - start, 1))
            print(f"    {number!r}: {tuple(seconds)},  # (--fast, full) seconds", flush=True)
        print("},")


if __name__ == "__main__":
    main(sys.argv[1:])
