"""Shared test helpers."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from curveflow.store import StoreError, open_store


def _kill_once_stored(script: str, store: Path, states: int, *args: str) -> None:
    """Runs ``script`` (given the store's path and ``args``) in a new interpreter and kills it
    with SIGKILL once its store holds ``states`` states: a crash in the middle of a run."""
    process = subprocess.Popen([sys.executable, "-c", script, str(store), *args])
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and process.poll() is None:
            time.sleep(0.2)
            try:
                if len(open_store(store)) >= states:
                    break
            except StoreError:
                continue  # not made yet
        process.send_signal(signal.SIGKILL)
    finally:
        process.wait()
    assert process.returncode == -signal.SIGKILL, "the run ended before it was killed"


@pytest.fixture
def kill_once_stored() -> Callable[..., None]:
    """:func:`_kill_once_stored`, for the tests of what a crash leaves in a store."""
    return _kill_once_stored
