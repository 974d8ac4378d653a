"""Prints the unpinned tools and test dependencies that ``make lock`` resolves and pins.

They are read from pyproject.toml, so that the list of names lives in one place: the build
backend (``[build-system] requires``) and the ``dev`` extra with the extras it includes.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

PYPROJECT = Path(__file__).resolve().parent.parent / "pyproject.toml"


def requirements(extra: str, optional: dict[str, list[str]], name: str) -> list[str]:
    """The requirements of ``extra``, with the project's own extras (``name[a,b]``) expanded."""
    out: list[str] = []
    for requirement in optional[extra]:
        own = re.fullmatch(rf"{re.escape(name)}\[([^\]]+)\]", requirement.strip())
        if own:
            for included in own.group(1).split(","):
                out += requirements(included.strip(), optional, name)
        else:
            out.append(requirement)
    return out


def main() -> None:
    project = tomllib.loads(PYPROJECT.read_text())
    info = project["project"]
    names = [*project["build-system"]["requires"], *info["dependencies"]]
    names += requirements("dev", info["optional-dependencies"], info["name"])
    print("\n".join(dict.fromkeys(names)))


if __name__ == "__main__":
    main()
