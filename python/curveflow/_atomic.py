"""Files written whole or not at all: a writer writes into a temporary file beside its target,
which is renamed onto the target only when the writing ended without an error, so a crash, a
full disk or Ctrl-C in the middle never leaves a file that looks complete and is not."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

__all__ = ["written"]


@contextlib.contextmanager
def written(target: Path) -> Iterator[Path]:
    """The path to write ``target``'s contents to: in its folder (so that the rename is atomic),
    hidden, with its suffix (so that a writer that picks its format by the suffix picks the same).
    A target that exists and is no regular file (``/dev/stdout``, a named pipe, a device) is
    written itself: renaming a file onto it would replace what the caller asked to write to.

    >>> import tempfile
    >>> target = Path(tempfile.mkdtemp()) / "run.csv"
    >>> with written(target) as part:
    ...     _ = part.write_text("t\\n0\\n")
    ...     target.exists()
    False
    >>> target.read_text(), sorted(p.name for p in target.parent.iterdir())
    ('t\\n0\\n', ['run.csv'])
    >>> with written(target) as part:
    ...     _ = part.write_text("cut off")
    ...     raise OSError("disk full")
    Traceback (most recent call last):
    OSError: disk full
    >>> target.read_text(), sorted(p.name for p in target.parent.iterdir())
    ('t\\n0\\n', ['run.csv'])
    """
    if target.exists() and not target.is_file():
        yield target
        return
    part = target.with_name(f".{target.name}.{os.getpid()}.part{target.suffix}")
    try:
        yield part
        os.replace(part, target)
    except BaseException:
        part.unlink(missing_ok=True)
        raise
