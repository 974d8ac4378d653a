"""The pinned tool set: every tool and test dependency of pyproject.toml is pinned exactly in
requirements-dev.txt, within the range pyproject.toml allows, and that is what this venv runs."""

from __future__ import annotations

import importlib.metadata
import re
import subprocess
import sys
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parent.parent
LOCK = ROOT / "requirements-dev.txt"


def _pins() -> dict[str, str]:
    pins: dict[str, str] = {}
    for line in LOCK.read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, _, version = line.strip().partition("==")
            pins[canonicalize_name(name)] = version
    return pins


def _wanted() -> list[Requirement]:
    out = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "dev_requirements.py")],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return [Requirement(line) for line in out.splitlines()]


def test_every_line_of_the_lock_is_an_exact_pin() -> None:
    lines = [s for s in LOCK.read_text().splitlines() if s.strip() and not s.startswith("#")]
    assert lines and all(re.fullmatch(r"[A-Za-z0-9_.\-]+==[0-9][A-Za-z0-9_.+\-]*", s) for s in lines)


def test_every_tool_is_pinned_within_its_range_and_installed_at_the_pin() -> None:
    pins = _pins()
    wanted = _wanted()
    assert {"maturin", "pytest", "ruff", "mypy", "numpy", "hypothesis"} <= {
        canonicalize_name(r.name) for r in wanted
    }
    for requirement in [*wanted, Requirement("pip")]:
        name = canonicalize_name(requirement.name)
        assert name in pins, f"{name} is not pinned in {LOCK.name}: run make lock"
        assert requirement.specifier.contains(pins[name], prereleases=True), (name, pins[name])
        assert importlib.metadata.version(name) == pins[name], f"{name}: the venv is not the pinned set"
