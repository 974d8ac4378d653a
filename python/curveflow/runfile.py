"""Run files: one run described in TOML, resolved with every default filled in, then executed.

A run file has five tables; only ``[curve]``, ``[solver] dt`` and ``[solver] t_end`` are
required (``docs/run-files.md`` lists every key)::

    [curve]
    shape = "nonconvex"      # a built-in shape (`curveflow shapes`), or: file = "curve.csv"
    n = 3200  # a region: curves = [{ shape = ..., offset = [dx, dy] }, ...], region = "r.geojson"

    [flow]
    kind = "curvature"       # beta = -eps k + force
    eps = 1.0
    force = 10.0

    [redistribution]
    omega = 1.0              # kind = "mikula-sevcovic"; "none"; "prescribed" with alpha

    [solver]
    scheme = "higher-order"
    dt = 1.25e-5
    t_end = 0.02

    [output]
    formats = ["png", "csv"]

:func:`resolve` checks everything before anything runs (a bad key, value or file raises
:class:`RunFileError` naming it, with the line of the file) and returns a :class:`RunSpec`;
:meth:`RunSpec.to_toml` prints it back with every default filled in; :func:`execute` runs it
and writes the outputs, also those of a run that broke down.

>>> spec = resolve(tomllib.loads('[curve]\\nshape = "circle"\\nn = 32\\n[solver]\\ndt = 1e-3\\nt_end = 0.01'))
>>> spec.sections["solver"]["scheme"], spec.sections["curve"]["radius"]
('higher-order', 1.0)
>>> resolve({"curve": {"shape": "circel", "n": 32}, "solver": {"dt": 1e-3, "t_end": 0.01}})
Traceback (most recent call last):
...
curveflow.runfile.RunFileError: run: [curve] shape = "circel": unknown shape "circel"; did you mean ...
"""

from __future__ import annotations

import ast
import contextlib
import copy
import dataclasses
import difflib
import inspect
import json
import math
import os
import re
import subprocess
import tempfile
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any, Literal, NoReturn

import numpy as np
import numpy.typing as npt

import curveflow
from curveflow import _checks, _core, io, plot
from curveflow._optional import require
from curveflow.anisotropy import Anisotropy
from curveflow.curve import Curve
from curveflow.errors import (
    BreakdownError,
    InputError,
    InvalidParameterError,
    OutputError,
    RunInterrupted,
)
from curveflow.evolve import (
    DEFAULT_ATOL,
    DEFAULT_CONTACT,
    DEFAULT_RTOL,
    DEFAULT_SCHEME,
    ITERATION_DEFAULTS,
    SCHEMES,
    TOPOLOGIES,
    EvolveOptions,
    evolve,
)
from curveflow.forces import WindSpread
from curveflow.redistribution import Redistribution, TangentialVelocity
from curveflow.region import Region
from curveflow.region_solution import RegionSolution
from curveflow.shapes import by_name
from curveflow.solution import Solution, StepInfo

__all__ = [
    "FLOW_KINDS",
    "MAX_COUNT",
    "MAX_NODES",
    "MAX_SAVED_MB",
    "MAX_STEPS",
    "OUTPUT_FORMATS",
    "REDISTRIBUTION_KINDS",
    "SECTIONS",
    "AlphaExpression",
    "RunFileError",
    "RunResult",
    "RunSpec",
    "SegmentationSpec",
    "apply_overrides",
    "did_you_mean",
    "execute",
    "load",
    "load_any",
    "loads",
    "resolve",
    "write_outputs",
]

SECTIONS: tuple[str, ...] = ("curve", "flow", "redistribution", "solver", "output")
"""The tables of a run file, in the order they are printed."""

FLOW_KINDS: dict[str, str] = {"curvature": "CurvatureFlow", "surface-diffusion": "SurfaceDiffusion"}
"""``[flow] kind`` → the class of :mod:`curveflow` it builds (its parameters are the table's keys)."""

REDISTRIBUTION_KINDS: tuple[str, ...] = ("auto", "none", "mikula-sevcovic", "prescribed")
"""``[redistribution] kind``: ``"auto"`` (the default: :func:`curveflow.evolve`'s, none with a
fixed dt, the asymptotically uniform one of an adaptive run), α = 0, a
:class:`~curveflow.Redistribution`, a prescribed α."""

OUTPUT_FORMATS: dict[str, tuple[str, ...]] = {
    "png": (".png", "-diagnostics.png"),
    "gif": (".gif",),
    "mp4": (".mp4",),
    "csv": (".csv",),
    "npz": (".npz",),
    "geojson": (".geojson",),
    "svg": (".svg",),
    "netcdf": (".nc",),
}
"""``[output] formats`` → the files each writes (name + suffix)."""

MAX_NODES: int = _checks.MAX_NODES
"""The most nodes a curve may have (``[curve] n``, ``resample``): the core's own cap, checked here
first so that a mistyped size is an error naming its line, not an allocation that aborts."""

MAX_STEPS: int = _core.MAX_STEPS
"""The most time steps (``t_end / dt``) a run may take, the core's cap too (a run keeps a few bytes
a step), checked here first to name the line; also the largest ``save_every``. A ``dt`` many
orders too small (``1e-300`` for ``t_end = 1``) is a mistake to report, not a run that never ends."""

MAX_COUNT = 10**9
"""The largest of the other counts (``max_iter``, ``max_sweeps`` and any integer of a flow,
``snapshots``, ``frames``, ``fps``): far above any useful value, and within the core's 32 bits."""

MAX_SAVED_MB = 256
"""The default of ``[output] max_saved_mb``: the most megabytes (10⁶ bytes) of saved states a run
file may ask for. The states are kept in memory for the whole run and all of them go into the
``.npz``; beyond a few hundred megabytes that is nearly always a ``save_every`` left at 1 with a
small ``dt`` (170 000 states of the 100 nodes of Figure 5.2 are 272 MB), not a wish, and it is
refused before the run, with the ``save_every`` that fits."""

_STATE_BYTES_PER_NODE = 16
"""What a saved state costs per node: x and y as float64 (its diagnostics add a few numbers a state)."""

_WEIGHTS = ("eps1", "kappa1", "kappa2", "eps2")
_EVOLVE_DEFAULTS: dict[str, Any] = {
    name: p.default for name, p in inspect.signature(evolve).parameters.items() if p.default is not p.empty
} | ITERATION_DEFAULTS
_EVOLVE_STEP_DEFAULTS: dict[str, float] = {"rtol": DEFAULT_RTOL, "atol": DEFAULT_ATOL}
"""The tolerances of an adaptive run when [solver] gives neither dt nor them."""
_PLOT_DEFAULTS: dict[str, Any] = {
    "snapshots": inspect.signature(plot.plot_solution).parameters["snapshots"].default,
    "fps": inspect.signature(plot.animate).parameters["fps"].default,
    "frames": inspect.signature(plot.animate).parameters["frames"].default,
}
_DEFAULT_FORMATS = ("png", "csv", "npz")
_OWNERS: dict[str, str] = {
    **dict.fromkeys(("shape", "file", "format", "n", "resample", "index", "level"), "curve"),
    **dict.fromkeys(("eps", "force"), "flow"),
    **dict.fromkeys(("omega", "alpha", "max_speed", *_WEIGHTS), "redistribution"),
    **dict.fromkeys(
        ("dt", "t_end", *(set(_EVOLVE_DEFAULTS) - {"redistribution", "callback"})),
        "solver",
    ),
    **dict.fromkeys(("dir", "name", "formats", "max_saved_mb", "store", *_PLOT_DEFAULTS), "output"),
}
"""Which table a key belongs in, to say so when it is written at the top level."""


class RunFileError(InputError):
    """A run file or an override is malformed: the message names the key, its value and what is allowed."""


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items()) + " }"
    return json.dumps(str(value))


def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


_SHOWN = 80
"""Values longer than this many characters are cut short in messages."""


def _cut(text: str, length: int | None = None) -> str:
    """``text`` for a message: a 300-character name or a 5000-character expression is shown by its start.

    ``length`` is the length to tell where ``text`` quotes a string (``repr``, TOML): its quotes and
    escapes are not the string's, and the user counts the name they wrote, not its quoted form.
    """
    told = len(text) if length is None else length
    return text if len(text) <= _SHOWN else f"{text[: _SHOWN - 20]}... ({told} characters)"


def _brief(value: Any) -> str:
    """``value`` as TOML for a message, cut short; a string's length is its own, without the quotes.

    >>> _brief(10**5000), _brief("a" * 300)[:8], _brief("a" * 300)[-16:]
    ('<an integer of more than 4300 digits>', '"aaaaaaa', '(300 characters)')
    """
    try:
        return _cut(_toml_value(value), len(value) if isinstance(value, str) else None)
    except ValueError:  # Python will not print an integer of more than 4300 digits
        return "<an integer of more than 4300 digits>"


def did_you_mean(word: str, options: Sequence[str]) -> str:
    """``"; did you mean X?"`` for the option closest to ``word``, or nothing.

    >>> did_you_mean("circel", ["circle", "ellipse"]), did_you_mean("SOLVER", ["solver"])
    ('; did you mean "circle"?', '; did you mean "solver"?')
    """
    # Case apart: `SOLVER` is as close to `solver` as a name gets.
    by_lower = {option.lower(): option for option in options}
    close = difflib.get_close_matches(word.lower(), list(by_lower), n=1, cutoff=0.6)
    return f"; did you mean {_toml_value(by_lower[close[0]])}?" if close else ""


@dataclass(frozen=True)
class _Origin:
    """Where the keys of a run come from, so that messages can point at them."""

    name: str
    text: str = ""
    overrides: dict[str, str] = field(default_factory=dict)
    base: Path = field(default_factory=Path.cwd)

    def where(self, section: str, key: str | None = None) -> str:
        """``--set section.key`` (or ``--set section``, ``--out``) where one gave the key, else
        ``file:line`` of the key (``key`` ``None``: of the table)."""
        given = self.given_by(section, key)
        if given is not None:
            return given
        line = self._line(section, key)
        return f"{self.name}:{line}" if line else self.name

    def given_by(self, section: str, key: str | None = None) -> str | None:
        """The ``--set`` (or ``--out``) that gave the key or its whole table, or ``None``: from the file."""
        dotted = section if key is None else f"{section}.{key}"
        for overridden in (dotted, section):
            if overridden in self.overrides:
                return f"{self.overrides[overridden]} {overridden}"
        return None

    def _line(self, section: str, key: str | None) -> int | None:
        dotted = section if key is None else f"{section}.{key}"
        current = ""
        for number, raw in enumerate(self.text.splitlines(), start=1):
            line = raw.strip()
            header = re.fullmatch(r"\[\s*([^\]]+?)\s*\]\s*(#.*)?", line)
            if header:
                current = header.group(1).strip('"')
                if key is None and current == section:
                    return number
                continue
            if key is not None and current == section and re.match(rf'"?{re.escape(key)}"?\s*=', line):
                return number
            if current == "" and re.match(rf"{re.escape(dotted)}\s*=", line):
                return number
        return None


class _BadValueError(Exception):
    """A value does not fit; the text says what would."""


@dataclass(frozen=True)
class _Check:
    expects: str
    parse: Callable[[Any], Any]


def _number(low: float | None = None, *, strict: bool = False) -> _Check:
    bound = "" if low is None else f" {'>' if strict else '>='} {low:g}"

    def parse(value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise _BadValueError(f"expected a number{bound}")
        try:
            v = float(value)
        except OverflowError:  # an integer beyond the range of a float
            v = math.inf
        if not math.isfinite(v) or (low is not None and (v <= low if strict else v < low)):
            raise _BadValueError(f"expected a finite number{bound}")
        return v

    return _Check(f"a number{bound}", parse)


def _integer(low: int | None = None, high: int | None = None, what: str = "") -> _Check:
    """An integer (not a boolean: ``n = true`` is not 1 node) in ``[low, high]``; ``what`` says why
    ``high`` is the bound. Counts are bounded so that a mistyped size fails here, with its line,
    instead of overflowing the core's integers or allocating without end."""
    bound = "" if low is None else f" >= {low}"
    if high is not None:
        bound += f"{' and' if bound else ''} <= {high:_}"
    reason = f" ({what})" if what else ""

    def parse(value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise _BadValueError(f"expected an integer{bound}")
        if (low is not None and value < low) or (high is not None and value > high):
            raise _BadValueError(f"expected an integer{bound}{reason}")
        return value

    return _Check(f"an integer{bound}", parse)


_NODES = _integer(4, MAX_NODES, "the most nodes a curve may have")
_COUNT = _integer(1, MAX_COUNT)
_STATES_DRAWN = _integer(2, MAX_COUNT)
"""Snapshots and frames: the first and the last state are always drawn, so 1 would mean 2."""


def _string() -> _Check:
    def parse(value: Any) -> str:
        if not isinstance(value, str) or not value:
            raise _BadValueError("expected a non-empty string")
        return value

    return _Check("a string", parse)


def _boolean() -> _Check:
    def parse(value: Any) -> bool:
        if not isinstance(value, bool):
            raise _BadValueError("expected true or false")
        return value

    return _Check("true or false", parse)


def _path() -> _Check:
    """A path: a non-empty string, ``~`` expanded to the home folder (as a shell would, so that
    ``dir = "~/runs"`` does not make a folder named ``~``)."""

    def parse(value: Any) -> str:
        text: str = _string().parse(value)
        if "\0" in text:
            raise _BadValueError("expected a path, without the NUL character")
        try:
            return str(Path(text).expanduser())
        except RuntimeError as err:  # ~user of no such user, or no home folder
            raise _BadValueError(f"cannot expand {text.split('/')[0]}: {err}") from None

    return _Check("a path", parse)


def _file_name() -> _Check:
    """The stem of the output files: one name, no folder (that is ``[output] dir``), and not only
    dots (``"."`` would make ``..gif``, which Pillow takes for a name without an extension)."""

    def parse(value: Any) -> str:
        text: str = _string().parse(value)
        if any(c in text for c in "/\\\0"):
            raise _BadValueError(
                "expected a file name without a directory (the directory is [output] dir) or NUL character"
            )
        if not text.strip("."):
            raise _BadValueError("expected a file name with more than dots in it")
        return text

    return _Check("a file name", parse)


def _choice(options: Sequence[str], what: str = "value") -> _Check:
    listed = ", ".join(_toml_value(o) for o in options)

    def parse(value: Any) -> str:
        if not isinstance(value, str):
            raise _BadValueError(f"expected a string, one of {listed}")
        if value not in options:
            raise _BadValueError(
                f"unknown {what} {_brief(value)}{did_you_mean(value, options)} (allowed: {listed})"
            )
        return value

    return _Check(f"one of {listed}", parse)


def _number_list() -> _Check:
    """A list of numbers (``save_at``; evolve checks their range and order)."""

    def parse(value: Any) -> list[float]:
        if not isinstance(value, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
        ):
            raise _BadValueError("expected a list of numbers (times)")
        return [float(v) for v in value]

    return _Check("a list of times", parse)


def _choices(options: Sequence[str], what: str) -> _Check:
    one = _choice(options, what)

    def parse(value: Any) -> list[str]:
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, list) or not value:
            raise _BadValueError(f"expected a list of {what}s, each {one.expects}")
        return list(dict.fromkeys(one.parse(v) for v in value))

    return _Check(f"a list of {what}s", parse)


def _number_or_expression() -> _Check:
    def parse(value: Any) -> float | str:
        if isinstance(value, str):
            try:
                AlphaExpression(value)
            except InvalidParameterError as err:
                raise _BadValueError(str(err)) from None
            return value
        number: float = _number().parse(value)
        return number

    return _Check('a number or an expression in theta, i and n such as "sin(theta)"', parse)


def _is_about(message: str, key: str) -> bool:
    """Whether the error ``message`` is about the parameter ``key``: curveflow's checks, in Python and
    in the core, begin with the parameter they refuse (``eps = -1.0 is not allowed``, ``unknown solver
    'x'``, ``unknown initial guess "x"``, ``scheme 'x' does not apply``); a mere mention (the ``a`` of
    an ellipse in "must be a finite number") is not.

    >>> _is_about("radius = -1 is not allowed: shape sizes must be finite and > 0", "radius")
    True
    >>> _is_about('unknown initial guess "x": choose "previous" or "extrapolate"', "initial_guess")
    True
    >>> _is_about("radius = -1 is not allowed: it must be a finite number > 0", "a")
    False
    """
    name = re.escape(key).replace("_", "[ _]")
    return re.match(rf"(?:unknown )?{name}(?: = | ['\"]| \w+ ['\"])", message) is not None


class _Table:
    """One table of a run file; remembers the keys asked for, to name the unknown ones."""

    def __init__(self, origin: _Origin, section: str, data: Any) -> None:
        if not isinstance(data, dict):
            raise RunFileError(
                f"{origin.where(section)}: {section} must be a table [{section}], got {_brief(data)}"
            )
        self.origin, self.section, self.data = origin, section, data
        self.asked: list[str] = []

    def fail(self, key: str, problem: str, *also: str) -> NoReturn:
        """Refuses ``key``'s value, at where it came from; ``also`` are keys of this table that the
        problem is about too (``t_end`` with ``dt``), named beside it where given."""
        shown = f" = {_brief(self.data[key])}" if key in self.data else ""
        keys = [key, *(k for k in also if k in self.data)]
        where = ", ".join(dict.fromkeys(self.origin.where(self.section, k) for k in keys))
        raise RunFileError(f"{where}: [{self.section}] {key}{shown}: {problem}")

    def refuse(self, err: InputError, *together: tuple[_Table, str]) -> NoReturn:
        """Raises ``err``, from building what the table describes (a shape, a flow, the run), as a
        :class:`RunFileError` at where the values it is about came from, as :meth:`fail` does for the
        table's own checks: the line of each key in the file or the ``--set`` that gave it.

        The keys are ``together``, the keys of a combination that the caller knows ``err`` to be
        about (``omega`` with ``kappa1``; of any table), those given; else the key of this table that
        ``err`` is about (:func:`_is_about`); else, where it names none, the table for its keys from
        the file and each ``--set`` that changed it: those are the values it can be about.
        """
        named = [(table, key) for table, key in together if key in table.data]
        named = named or [(self, key) for key in self.data if _is_about(str(err), key)][:1]
        if named:
            sources = [table.origin.where(table.section, key) for table, key in named]
            sections = [table.section for table, _ in named]
        else:
            whole = self.origin.where(self.section)
            sources = [self.origin.given_by(self.section, key) or whole for key in self.data] or [whole]
            sections = [self.section]
        where = ", ".join(dict.fromkeys(sources))
        tables = ", ".join(f"[{section}]" for section in dict.fromkeys(sections))
        raise RunFileError(f"{where}: {tables}: {err}") from None

    def get(self, key: str, check: _Check, default: Any = ...) -> Any:
        self.asked.append(key)
        if key not in self.data:
            if default is ...:
                # A misspelt required key is missed before it is unknown: name it here.
                spare = [k for k in self.data if k not in self.asked]
                close = difflib.get_close_matches(key, spare, n=1, cutoff=0.6)
                where = self.origin.where(self.section, close[0]) if close else ""
                hint = f"; did you misspell it as {close[0]} ({where})?" if close else ""
                raise RunFileError(
                    f"{self.origin.where(self.section)}: [{self.section}] needs {key} ({check.expects}){hint}"
                )
            return default
        try:
            return check.parse(self.data[key])
        except _BadValueError as bad:
            problem = str(bad)
        self.fail(key, problem)

    def finish(self, context: str = "") -> None:
        for key in self.data:
            if key not in self.asked:
                allowed = ", ".join(self.asked) or "none"
                raise RunFileError(
                    f"{self.origin.where(self.section, key)}: unknown key [{self.section}] {key}"
                    f"{did_you_mean(key, self.asked)} (allowed{context}: {allowed})"
                )


class AlphaExpression:
    """A prescribed tangential velocity written as text: an expression in ``theta`` (the node's
    parameter angle 2πi/n), ``i`` (the node index) and ``n``, with ``pi``, ``e`` and NumPy's
    elementary functions.

    >>> AlphaExpression("sin(2*pi*i/n)")(np.array([0.0, np.pi / 2, np.pi, 3 * np.pi / 2])).round(12).tolist()
    [0.0, 1.0, 0.0, -1.0]
    >>> AlphaExpression("1/0")(np.zeros(2)).tolist(), AlphaExpression("9**9**9")(np.zeros(1)).tolist()
    ([nan, nan], [nan])
    >>> AlphaExpression("__import__('os')")
    Traceback (most recent call last):
    ...
    curveflow.errors.InvalidParameterError: "__import__('os')": unknown function __import__ (known: sin, ...)
    >>> AlphaExpression("(-1)**0.5")(np.zeros(2))
    Traceback (most recent call last):
    ...
    curveflow.errors.InvalidParameterError: alpha must be real, but "(-1)**0.5" gives complex values ...

    A text that is not such an expression raises :class:`~curveflow.InvalidParameterError` (a
    ``ValueError``) saying what is not allowed.
    """

    FUNCTIONS: dict[str, Callable[..., Any]] = {
        name: getattr(np, name)
        for name in (
            "sin",
            "cos",
            "tan",
            "arcsin",
            "arccos",
            "arctan",
            "sinh",
            "cosh",
            "tanh",
            "exp",
            "log",
            "sqrt",
        )
    } | {"abs": np.abs}
    NAMES = ("theta", "i", "n", "pi", "e")
    _NODES = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Call, ast.Name, ast.Load, ast.Constant)
    _OPERATORS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.Mod, ast.USub, ast.UAdd)

    def __init__(self, text: str) -> None:
        shown = _cut(repr(text), len(text))
        try:
            tree = ast.parse(text, mode="eval")
            self._check(tree, shown)
            code = compile(ast.fix_missing_locations(_Floats().visit(tree)), "<alpha>", "eval")
        except SyntaxError as err:
            raise InvalidParameterError(f"{shown} is not an expression: {err.msg}") from None
        except (RecursionError, MemoryError):  # Python's parser and compiler recurse on nesting
            raise InvalidParameterError(f"{shown}: too long or too deeply nested for an expression") from None
        self.text = text
        self._code = code

    def _check(self, tree: ast.Expression, shown: str) -> None:
        """Allows numbers, the names, the operators and calls of the functions, nothing else (no
        attributes, no builtins), so that evaluating the text can do nothing but arithmetic."""
        called = {id(node.func) for node in ast.walk(tree) if isinstance(node, ast.Call)}
        for node in ast.walk(tree):
            if isinstance(node, self._OPERATORS):
                continue
            if not isinstance(node, self._NODES) or (
                isinstance(node, ast.Constant) and not _is_number(node.value)
            ):
                raise InvalidParameterError(
                    f"{shown}: {type(node).__name__} is not allowed (numbers, + - * / ** %, calls)"
                )
            if isinstance(node, ast.Call):
                name = node.func.id if isinstance(node.func, ast.Name) else "?"
                if name not in self.FUNCTIONS:
                    known = ", ".join(self.FUNCTIONS)
                    raise InvalidParameterError(
                        f"{shown}: unknown function {name} (known: {known}; one argument each)"
                    )
                if node.keywords or len(node.args) != 1:
                    given = len(node.args) + len(node.keywords)
                    raise InvalidParameterError(
                        f"{shown}: {name} takes one argument, without a name, got "
                        f"{given}{' by name' if node.keywords else ''}: {name}(theta)"
                    )
            elif isinstance(node, ast.Name) and node.id in self.FUNCTIONS and id(node) not in called:
                raise InvalidParameterError(f"{shown}: {node.id} is a function; call it: {node.id}(theta)")
            elif isinstance(node, ast.Name) and node.id not in self.NAMES and node.id not in self.FUNCTIONS:
                known = ", ".join(self.NAMES)
                raise InvalidParameterError(f"{shown}: unknown name {node.id} (known: {known})")

    def __call__(self, theta: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        n = len(theta)
        scope: dict[str, Any] = {"theta": theta, "i": np.arange(n, dtype=np.float64), "n": float(n)}
        scope |= {"pi": np.pi, "e": np.e, **self.FUNCTIONS}
        try:
            with np.errstate(all="ignore"):
                value = eval(self._code, {"__builtins__": {}}, scope)
        except ArithmeticError:
            value = np.nan
        if np.iscomplexobj(value):  # Python's power of a negative float: (-1.0)**0.5 is 1j
            shown = _cut(json.dumps(self.text), len(self.text))
            raise InvalidParameterError(
                f"alpha must be real, but {shown} gives complex values (a negative number to a "
                "fractional power, such as (-1)**0.5, is complex): write one real at every node"
            )
        return np.broadcast_to(np.asarray(value, dtype=np.float64), theta.shape).copy()

    def __repr__(self) -> str:
        return f"AlphaExpression({self.text!r})"


class _Floats(ast.NodeTransformer):
    """Makes every number a float, so that ``9**9**9`` overflows at once instead of computing digits."""

    def visit_Constant(self, node: ast.Constant) -> ast.Constant:
        if isinstance(node.value, (int, float)):
            try:
                value = float(node.value)
            except OverflowError:  # an integer literal beyond the floats, as 1e400 is: infinite
                value = math.inf
            return ast.copy_location(ast.Constant(value), node)
        return node


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


@dataclass(frozen=True)
class RunSpec:
    """A resolved run: every key of every table with its value (``None`` for an optional key not
    given), and the objects built from them."""

    sections: dict[str, dict[str, Any]]
    curve: Curve | Region = field(repr=False)
    flow: Any = field(repr=False)
    redistribution: Redistribution | TangentialVelocity | Literal["auto"] | None = field(repr=False)
    source: str = "run"

    @property
    def is_region(self) -> bool:
        """Whether the run is a region run (it returns a :class:`~curveflow.RegionSolution`): several
        curves or a GeoJSON region in ``[curve]``, or a ``[solver] topology`` other than ``"off"``."""
        return isinstance(self.curve, Region) or self.sections["solver"].get("topology", "off") != "off"

    @property
    def evolve_options(self) -> EvolveOptions:
        """The keyword arguments of :func:`curveflow.evolve` (all but curve, flow, redistribution)."""
        return _evolve_options(self.sections["solver"])

    @property
    def output(self) -> dict[str, Any]:
        """The ``[output]`` table."""
        return self.sections["output"]

    @property
    def output_files(self) -> list[Path]:
        """Every file that the run writes (the files of each of `[output] formats`)."""
        return _output_files(self.output)

    def to_toml(self) -> str:
        """The run file with every default filled in; ``tomllib`` reads it back to the same run."""
        # A file name may hold a line break, which would end the comment and break the TOML.
        source = " ".join(str(self.source).splitlines())
        lines = [f"# {source}, resolved by curveflow {curveflow.__version__}"]
        for section in SECTIONS:
            lines += ["", f"[{section}]"]
            for key, value in self.sections[section].items():
                lines.append(
                    f"# {key}: not set" if value is None else f"{_toml_key(key)} = {_toml_value(value)}"
                )
        return "\n".join(lines) + "\n"


_TOO_MANY_DIGITS = "an integer of more than 4300 digits (Python reads no longer ones)"


def load(path: str | Path, overrides: Sequence[str] = (), *, out: str | None = None) -> RunSpec:
    """Reads and resolves the run file at ``path``: :func:`loads` of its text, curve files
    relative to its folder; ``~`` in ``path`` is the home folder."""
    file = Path(os.path.expanduser(path))  # ~user of no such user stays as it is: "no such run file"
    text = read_text(file)
    return loads(text, overrides, out=out, source=str(file), base=file.resolve().parent, name=file.stem)


def load_any(
    path: str | Path, overrides: Sequence[str] = (), *, out: str | None = None
) -> RunSpec | SegmentationSpec:
    """:func:`load`, or for a file with a ``[segment]`` table (a segmentation of an image,
    docs/run-files.md) its :class:`SegmentationSpec`."""
    file = Path(os.path.expanduser(path))
    data, origin = _prepared(read_text(file), overrides, out, str(file), file.resolve().parent)
    if SEGMENT_TABLE not in data:
        return resolve(data, origin=origin, name=file.stem)
    return resolve_segmentation(data, origin=origin, name=file.stem)


SEGMENT_TABLE = "segment"
"""The table that makes a run file a segmentation: ``[segment]`` with ``image`` and the keyword
arguments of :func:`curveflow.segment`, and ``[output]`` with ``dir`` and ``name``."""

_SEGMENT_NUMBERS = (
    "sigma",
    "eps",
    "speed",
    "lambda1",
    "lambda2",
    "contrast",
    "alpha",
    "attraction",
    "spacing",
    "dt",
    "t_end",
    "window",
    "tol",
)


@dataclass(frozen=True)
class SegmentationSpec:
    """A resolved segmentation run file: the image, the init (``"box"``, ``"grid"``, seed points
    as :class:`~curveflow.segmentation.Seeds`, or the path of a mask picture), the other keyword
    arguments of :func:`curveflow.segment`, and where the outputs go."""

    image: Path
    init: Any
    options: dict[str, Any]
    out: Path
    name: str
    sections: dict[str, dict[str, Any]]
    source: str = "run"

    def to_toml(self) -> str:
        """The run file with every default filled in."""
        source = " ".join(str(self.source).splitlines())
        lines = [f"# {source}, resolved by curveflow {curveflow.__version__}"]
        for section, table in self.sections.items():
            lines += ["", f"[{section}]"] + [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in table.items()]
        return "\n".join(lines) + "\n"


def _segmentation_init() -> _Check:
    def parse(value: Any) -> str | list[list[float]]:
        if isinstance(value, str) and value:
            return value
        pair = _number()
        if isinstance(value, list) and value and all(isinstance(p, list) and len(p) == 2 for p in value):
            return [[pair.parse(v) for v in p] for p in value]
        raise _BadValueError(
            'expected "box", "grid", the path of a mask picture, or seed points [[row, col], ...]'
        )

    return _Check('"box", "grid", a mask picture\'s path or [[row, col], ...]', parse)


def resolve_segmentation(data: Mapping[str, Any], *, origin: _Origin, name: str = "run") -> SegmentationSpec:
    """Checks a segmentation run file (``[segment]`` and ``[output]``) and fills in every default,
    the defaults of :func:`curveflow.segment`."""
    from curveflow.segmentation import Seeds, segment
    from curveflow.segmentation.chan_vese import POLARITIES
    from curveflow.segmentation.segmenter import EDGES, MODELS, OBJECTS

    for key in data:
        if key not in (SEGMENT_TABLE, "output"):
            raise RunFileError(
                f"{origin.where(key)}: a segmentation run file has the tables [segment] and [output], "
                f"not {key!r}"
            )
    defaults = {name: p.default for name, p in inspect.signature(segment).parameters.items()}
    table = _Table(origin, SEGMENT_TABLE, data[SEGMENT_TABLE])
    image = origin.base / table.get("image", _path())
    init = table.get("init", _segmentation_init(), defaults["init"])
    radius = table.get("radius", _number(0.0, strict=True), 5.0)
    section: dict[str, Any] = {"image": str(image), "init": init, "radius": radius}
    for key, names in (("model", MODELS), ("polarity", POLARITIES), ("objects", OBJECTS), ("edge", EDGES)):
        section[key] = table.get(key, _choice(names, key), defaults[key])
    for key in _SEGMENT_NUMBERS:
        section[key] = table.get(key, _number(0.0), defaults[key])
    # The balloon inflates (> 0) or shrinks (< 0) the contour: either sign.
    section["balloon"] = table.get("balloon", _number(), defaults["balloon"])
    section["refine"] = table.get("refine", _boolean(), defaults["refine"])
    table.finish()
    output = _Table(origin, "output", data.get("output", {}))
    out = Path(output.get("dir", _path(), "curveflow-out")).resolve()
    stem = output.get("name", _file_name(), name)
    output.finish(" in a segmentation run file")
    if isinstance(init, list):
        chosen: Any = Seeds(init, radius=radius)
    elif init in ("box", "grid"):
        chosen = init
    else:
        chosen = origin.base / init
        section["init"] = str(chosen)
    options = {k: v for k, v in section.items() if k not in ("image", "init", "radius")}
    return SegmentationSpec(
        image,
        chosen,
        options,
        out,
        stem,
        {SEGMENT_TABLE: section, "output": {"dir": str(out), "name": stem}},
        source=origin.name,
    )


def read_text(file: Path) -> str:
    """The text of the run file ``file``, or a :class:`RunFileError` saying why it cannot be read."""
    try:
        return file.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RunFileError(f"{file}: no such run file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise RunFileError(f"{file}: cannot read the run file: {err}") from None


def parse(text: str, source: str) -> dict[str, Any]:
    """The tables of the run file ``text`` (from ``source``, for the messages). A byte-order mark
    at the start (Windows editors write one) is not part of the TOML: it is dropped."""
    try:
        return tomllib.loads(text.removeprefix("\ufeff"))
    except tomllib.TOMLDecodeError as err:
        raise RunFileError(f"{source}: not valid TOML: {err}") from None
    except ValueError:  # tomllib's only other error: Python reads no integer of more than 4300 digits
        raise RunFileError(f"{source}: not valid TOML: {_TOO_MANY_DIGITS}") from None


def loads(
    text: str,
    overrides: Sequence[str] = (),
    *,
    out: str | None = None,
    source: str = "<run>",
    base: Path | None = None,
    name: str = "run",
) -> RunSpec:
    """Resolves the run file ``text``; ``overrides`` are ``"section.key=value"`` texts (values in
    TOML, bare words as strings), ``out`` replaces ``[output] dir``, ``base`` is the folder that
    relative curve files are in (default: the current one) and ``name`` the default output name.
    A byte-order mark at the start is dropped (:func:`parse`)."""
    data, origin = _prepared(text, overrides, out, source, base)
    return resolve(data, origin=origin, name=name)


def _prepared(
    text: str, overrides: Sequence[str], out: str | None, source: str, base: Path | None
) -> tuple[dict[str, Any], _Origin]:
    """The tables of the run file ``text`` with the overrides and ``out`` applied, and where each
    key came from."""
    text = text.removeprefix("\ufeff")
    data = apply_overrides(parse(text, source), overrides)
    changed = {item.partition("=")[0].strip(): "--set" for item in overrides}
    if out is not None:
        output = data.setdefault("output", {})
        if isinstance(output, dict):
            output["dir"] = out
        changed["output.dir"] = "--out"
    return data, _Origin(source, text, changed, base or Path.cwd())


def apply_overrides(data: dict[str, Any], overrides: Sequence[str]) -> dict[str, Any]:
    """``data`` with each ``"dotted.key=value"`` applied; the value is read as TOML, else taken as text;
    ``"section={...}"`` replaces a whole table.

    >>> apply_overrides({"solver": {"dt": 0.1}}, ["solver.dt=1e-3", "curve.shape=circle", "output.fps=[1]"])
    {'solver': {'dt': 0.001}, 'curve': {'shape': 'circle'}, 'output': {'fps': [1]}}
    >>> apply_overrides({"redistribution": {"omega": 10}}, ['redistribution={kind="none"}'])
    {'redistribution': {'kind': 'none'}}
    """
    result = copy.deepcopy(data)
    for item in overrides:
        key, sep, raw = item.partition("=")
        parts = key.strip().split(".")
        try:
            value = tomllib.loads(f"v = {raw.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = raw.strip()
        except ValueError:
            raise RunFileError(f"--set {key.strip()}: {_TOO_MANY_DIGITS}") from None
        if not sep or not all(parts) or (len(parts) < 2 and not isinstance(value, dict)):
            raise RunFileError(
                f"--set {_cut(repr(item), len(item))}: expected section.key=value (e.g. solver.dt=1e-4) "
                'or section={...} to replace a table (e.g. redistribution={kind="none"})'
            )
        table = result
        for part in parts[:-1]:
            table = table.setdefault(part, {})
            if not isinstance(table, dict):
                raise RunFileError(f"--set {_cut(repr(item), len(item))}: {part} is not a table")
        table[parts[-1]] = value
    return result


def resolve(data: Mapping[str, Any], *, origin: _Origin | None = None, name: str = "run") -> RunSpec:
    """Checks a run given as nested mappings (a parsed run file) and fills in every default.

    Builds the curve (reading its file), the flow and the redistribution, and checks the
    solver options with :func:`curveflow.evolve` for zero steps. Raises :class:`RunFileError`
    (or another :class:`~curveflow.InputError`) naming what is wrong.
    """
    origin = origin or _Origin(name)
    for key in data:
        if key not in SECTIONS:
            owner = _OWNERS.get(key)
            hint = f"; it belongs in [{owner}]" if owner else did_you_mean(key, SECTIONS)
            # A `--set solvr.dt=…` made the table: name it, not the file.
            made = [
                f"{how} {dotted}" for dotted, how in origin.overrides.items() if dotted.split(".")[0] == key
            ]
            where = made[0] if made else origin.where(key)
            raise RunFileError(
                f"{where}: unknown table or key {key!r} at the top level{hint} "
                f"(the tables: {', '.join(SECTIONS)})"
            )
    tables = {s: _Table(origin, s, data.get(s, {})) for s in SECTIONS}
    curve_section, curve = _resolve_curve(tables["curve"], origin)
    flow_section, flow = _resolve_flow(tables["flow"])
    nodes = curve.n_nodes if isinstance(curve, Region) else curve.n
    red_section, redistribution = _resolve_redistribution(tables["redistribution"], nodes)
    solver = tables["solver"]
    region = isinstance(curve, Region) or solver.data.get("topology", "off") != "off"
    solver_section = _resolve_solver(solver, flow_section["kind"], region)
    output_section = _resolve_output(tables["output"], name)
    if region:
        _refuse_for_regions(tables, isinstance(redistribution, TangentialVelocity), output_section["store"])
    if not output_section["store"] or set(output_section["formats"]) & _ALL_STATES_FORMATS:
        _check_saved_size(solver, solver_section, nodes, output_section["max_saved_mb"])
    try:
        evolve(
            curve,
            flow,
            redistribution=redistribution,
            **(_evolve_options(solver_section) | {"t_end": 0.0, "save_at": None}),
        )
    except InputError as err:
        if flow_section["kind"] != "curvature":
            # A flow with a scheme of its own takes no other scheme and no prescribed alpha: the
            # error is about that key together with [flow] kind.
            kind = (tables["flow"], "kind")
            if _is_about(str(err), "scheme"):
                solver.refuse(err, kind, (solver, "scheme"))
            if isinstance(redistribution, TangentialVelocity):
                solver.refuse(err, kind, (tables["redistribution"], "alpha"))
            if "max_speed" in str(err):
                solver.refuse(err, kind, (tables["redistribution"], "max_speed"))
            if "takes no redistribution" in str(err):
                # A scheme that moves its nodes by itself (structure-preserving): the scheme and the
                # redistribution given together.
                weights = tables["redistribution"]
                solver.refuse(err, (solver, "scheme"), *[(weights, key) for key in weights.data])
        solver.refuse(err)  # a name that only the core knows (initial_guess, condition)
    sections = {
        "curve": curve_section,
        "flow": flow_section,
        "redistribution": red_section,
        "solver": solver_section,
        "output": output_section,
    }
    return RunSpec(sections, curve, flow, redistribution, source=origin.name)


def _refuse_for_regions(tables: Mapping[str, _Table], prescribed: bool, store: bool) -> None:
    """What a region run (several curves, a GeoJSON region, or a topology other than ``"off"``)
    cannot do yet, named at its key before anything runs."""
    why = 'this is a region run ([curve] curves or region, or [solver] topology other than "off")'
    if prescribed:
        tables["redistribution"].fail(
            "alpha",
            f"{why}, and a prescribed alpha has one value per node of one curve: use kind = "
            '"mikula-sevcovic" or "none"',
        )
    if store:
        tables["output"].fail(
            "store",
            f"{why}, which is kept in memory and run in one call: a store (and --resume) "
            "takes runs of one curve; remove store",
        )


_ALL_STATES_FORMATS = {"npz", "netcdf", "geojson", "svg"}
"""The outputs that hold every saved state; a streamed run (``[output] store``) keeps none in
memory, so only these make its saved states' size matter."""


def _check_saved_size(table: _Table, solver: Mapping[str, Any], nodes: int, limit_mb: float) -> None:
    """Refuses a run whose saved states would exceed ``limit_mb`` megabytes, before it runs: the
    initial state, every ``save_every``-th step and the last (the last step lands on ``t_end``)."""
    if solver["dt"] is None:
        return  # an adaptive run's steps are not known before it runs
    steps = math.ceil(solver["t_end"] / solver["dt"] * (1.0 - 1e-12))  # 0.17 / 1e-6 = 170000.00000000003
    states = 1 + -(-steps // solver["save_every"])
    size = states * nodes * _STATE_BYTES_PER_NODE
    limit = limit_mb * 1e6
    if size <= limit:
        return
    fits = int(limit // (nodes * _STATE_BYTES_PER_NODE)) - 1  # states besides the initial one
    megabytes = f"{size / 1e6:,.0f}" if size >= 1e7 else f"{size / 1e6:.2g}"
    fix = (
        f"raise save_every to {-(-steps // fits):_} or more, or [output] max_saved_mb above {megabytes}"
        if fits >= 1
        else f"raise [output] max_saved_mb above {megabytes}"
    )
    table.fail(
        "save_every",
        f"the run would save {states:_} states of {nodes:_} nodes, {megabytes} MB "
        f"({_STATE_BYTES_PER_NODE} bytes a node a state, kept in memory and written to the .npz), "
        f"more than [output] max_saved_mb = {limit_mb:g}: {fix}",
        "dt",
        "t_end",
    )


REGION_KEYS: tuple[str, ...] = ("curves", "region")
"""``[curve]`` keys that make the run a region run: ``curves``, a list of inline tables each
describing one curve as ``[curve]`` does (plus ``offset``), whose nesting decides the holes;
``region``, a GeoJSON file of Polygons/MultiPolygons with their holes."""


def _resolve_curve(table: _Table, origin: _Origin) -> tuple[dict[str, Any], Curve | Region]:
    given = [k for k in ("shape", "file", *REGION_KEYS) if k in table.data]
    if any(k in REGION_KEYS for k in given):
        if len(given) > 1:
            where = ", ".join(dict.fromkeys(origin.where("curve", k) for k in given))
            raise RunFileError(
                f"{where}: [curve] give one of shape, file, curves, region, not {' and '.join(given)}"
            )
        return _resolve_region(table, origin)
    return _resolve_one_curve(table, origin)


def _resolve_region(table: _Table, origin: _Origin) -> tuple[dict[str, Any], Region]:
    if "region" in table.data:
        raw = Path(table.get("region", _path()))
        path = raw if raw.is_absolute() else origin.base / raw
        table.finish(" with region (a GeoJSON file)")
        try:
            return {"region": str(path)}, Region.from_geojson(path)
        except OSError as err:
            table.fail("region", f"cannot read {path}: {err.strerror or err}")
        except json.JSONDecodeError as err:
            table.fail("region", f"{path} is not JSON: {err}")
        except InputError as err:
            table.fail("region", f"{path}: {err}")
    items = table.data["curves"]
    table.asked.append("curves")
    if not (isinstance(items, list) and items and all(isinstance(item, dict) for item in items)):
        table.fail(
            "curves",
            'expected a list of inline tables, e.g. [{ shape = "circle", offset = [1.5, 0.0] }, ...]',
        )
    table.finish(" with curves")
    resolved, curves = [], []
    for k, item in enumerate(items):
        sub = _Table(origin, f"curve.curves[{k}]", item)
        sub.asked.append("offset")
        offset = sub.data.get("offset", [0.0, 0.0])
        if not (isinstance(offset, list) and len(offset) == 2 and all(_is_number(v) for v in offset)):
            sub.fail("offset", "expected the shift of the curve as a list [dx, dy] of numbers")
        out, curve = _resolve_one_curve(sub, origin)
        # An inline table has no comments for the keys not set: they are left out.
        shift = [float(v) for v in offset]
        resolved.append({k: v for k, v in out.items() if v is not None} | {"offset": shift})
        curves.append(curve.xy + np.asarray(offset, dtype=np.float64))
    try:
        region = Region.from_curves(curves)
    except InputError as err:
        # The curves' list is long; the message names the curves by number and the place.
        raise RunFileError(f"{origin.where('curve', 'curves')}: [curve] curves: {err}") from None
    return {"curves": resolved}, region


def _resolve_one_curve(table: _Table, origin: _Origin) -> tuple[dict[str, Any], Curve]:
    catalog = dict(_core.shape_catalog())
    section = table.section
    has_shape, has_file = "shape" in table.data, "file" in table.data
    if has_shape == has_file:
        problem = (
            "give either shape or file, not both" if has_shape else "needs shape (a built-in curve) or file"
        )
        # Both given: where each came from; neither: the table.
        where = ", ".join(
            dict.fromkeys(origin.where(section, k) for k in ("shape", "file") if k in table.data)
        )
        regions = " (or, for a region: curves or region)" if section == "curve" else ""
        raise RunFileError(
            f"{where or origin.where(section)}: [{section}] {problem}{regions} "
            f"(shapes: {', '.join(catalog)}; "
            f"files: {', '.join(s for v in io.CURVE_FORMATS.values() for s in v)})"
        )
    out: dict[str, Any] = {}
    if has_shape:
        shape = table.get("shape", _choice(list(catalog), "shape"))
        params = catalog[shape][0]
        out = {"shape": shape, "n": table.get("n", _NODES, 200)}
        out |= {p: table.get(p, _number(), float(default)) for p, default in params}
        out["resample"] = table.get("resample", _NODES, None)
        table.finish(f" with shape {_toml_value(shape)}")
        try:
            curve = by_name(shape, out["n"], **{p: out[p] for p, _ in params})
        except InputError as err:
            table.refuse(err)
    else:
        raw = Path(table.get("file", _path()))
        path = raw if raw.is_absolute() else origin.base / raw
        default_format = _format_from_suffix(table, path)
        fmt = table.get("format", _choice(list(io.CURVE_FORMATS), "format"), default_format)
        out = {"file": str(path), "format": fmt}
        checks = {"index": _integer(), "n": _NODES, "level": _number()}
        out |= {key: table.get(key, checks[key], default) for key, default in io.READ_OPTIONS[fmt].items()}
        out["resample"] = table.get("resample", _NODES, None)
        table.finish(f" for {'an' if fmt[0] in 'aeiou' else 'a'} {fmt} file")
        options = {k: v for k, v in out.items() if k not in ("file", "format", "resample") and v is not None}
        try:
            curve = io.read_curve(path, format=fmt, **options)
        except InputError as err:
            raise RunFileError(f"{origin.where(section, 'file')}: [{section}] file: {err}") from None
    if out["resample"] is not None:
        curve = curve.resample(out["resample"])
    return out, curve


def _format_from_suffix(table: _Table, path: Path) -> str | None:
    if "format" in table.data:
        return None
    try:
        return io.curve_format(path)
    except InputError as err:
        table.fail("file", f"{err}; or give format = one of {', '.join(io.CURVE_FORMATS)}")


def _flow_class(table: _Table, kind: str) -> type:
    cls = getattr(curveflow, FLOW_KINDS[kind], None)
    if cls is None:
        available = [k for k, name in FLOW_KINDS.items() if hasattr(curveflow, name)]
        table.fail(
            "kind",
            f"this flow needs curveflow.{FLOW_KINDS[kind]}, which this version of curveflow "
            f"({curveflow.__version__}) does not have yet (available: {', '.join(available)})",
        )
    return cls  # type: ignore[no-any-return]


def _flow_parameters(cls: type) -> dict[str, Any]:
    if dataclasses.is_dataclass(cls):
        return {
            f.name: (... if f.default is dataclasses.MISSING else f.default)
            for f in dataclasses.fields(cls)
            if f.init
        }
    return {
        name: (... if p.default is p.empty else p.default)
        for name, p in inspect.signature(cls).parameters.items()
        if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
    }


_CURVATURE_OPTIONS = ("weight", "anisotropy", "power")
"""Keys of the curvature flow's general velocity (docs/velocities.md), shown in a resolved run only
where given, so that a run without them resolves as before."""

FORCE_LAWS: dict[str, tuple[str, ...]] = {
    "wind": ("rate", "direction", "length_to_breadth"),
    "anisotropy": ("m", "strength", "angle", "mobility"),
}
"""The built-in force laws a run file names in ``force = { law = "...", ... }``, with their parameters."""


def _anisotropy_parameters(sub: _Table) -> dict[str, Any]:
    out = {
        "m": sub.get("m", _COUNT, 4),
        "strength": sub.get("strength", _number(0.0), 0.0),
        "angle": sub.get("angle", _number(), 0.0),
    }
    mobility = sub.get("mobility", _number(0.0, strict=True), None)
    return out if mobility is None else out | {"mobility": mobility}


def _resolve_force_law(table: _Table) -> tuple[dict[str, Any], Any]:
    """``force = { law = "wind", rate = 1.0, direction = [1.0, 0.0], length_to_breadth = 2.0 }`` or
    ``force = { law = "anisotropy", m = 4, strength = 0.05, angle = 0.0 }``."""
    sub = _Table(table.origin, f"{table.section}.force", table.data["force"])
    law = sub.get("law", _choice(list(FORCE_LAWS), "force law"))
    out: dict[str, Any] = {"law": law}
    try:
        if law == "wind":
            out["rate"] = sub.get("rate", _number(), 1.0)
            sub.asked.append("direction")
            direction = sub.data.get("direction", [1.0, 0.0])
            if not (isinstance(direction, list) and len(direction) == 2):
                sub.fail("direction", "expected the wind direction as a list [ux, uy]")
            out["direction"] = [_number().parse(v) for v in direction]
            out["length_to_breadth"] = sub.get("length_to_breadth", _number(), 1.0)
            sub.finish(f" for law = {_toml_value(law)}")
            return out, WindSpread(out["rate"], tuple(out["direction"]), out["length_to_breadth"])
        out |= _anisotropy_parameters(sub)
        sub.finish(f" for law = {_toml_value(law)}")
        return out, Anisotropy(**{k: v for k, v in out.items() if k != "law"})
    except _BadValueError as bad:
        sub.fail("direction", str(bad))
    except InputError as err:
        sub.refuse(err)


def _resolve_curvature_options(table: _Table) -> dict[str, Any]:
    """The general velocity's keys that are given: ``weight``, ``power``, and ``anisotropy`` as an
    inline table ``{ m = 4, strength = 0.05, angle = 0.0 }``."""
    out: dict[str, Any] = {}
    if "weight" in table.data:
        out["weight"] = table.get("weight", _number(0.0))
    if "power" in table.data:
        out["power"] = table.get("power", _number(0.0, strict=True))
    if "anisotropy" in table.data:
        sub = _Table(table.origin, f"{table.section}.anisotropy", table.data["anisotropy"])
        out["anisotropy"] = _anisotropy_parameters(sub)
        sub.finish()
    table.asked += list(_CURVATURE_OPTIONS)
    return out


def _resolve_flow(table: _Table) -> tuple[dict[str, Any], Any]:
    kind = table.get("kind", _choice(list(FLOW_KINDS), "flow kind"), "curvature")
    cls = _flow_class(table, kind)
    out: dict[str, Any] = {"kind": kind}
    arguments: dict[str, Any] = {}
    for name, default in _flow_parameters(cls).items():
        if kind == "curvature" and name in _CURVATURE_OPTIONS:
            continue
        # A table without a law is left to the number check, whose message says what a force is.
        if name == "force" and isinstance(table.data.get("force"), dict) and "law" in table.data["force"]:
            table.asked.append("force")
            out["force"], arguments["force"] = _resolve_force_law(table)
        elif isinstance(default, str):
            out[name] = table.get(name, _string(), default)
        elif isinstance(default, int) and not isinstance(default, bool):
            out[name] = table.get(name, _COUNT, default)  # the integers of a flow are counts (max_sweeps)
        elif default is ... or isinstance(default, float):
            out[name] = table.get(name, _number(), default)
    if kind == "curvature":
        options = _resolve_curvature_options(table)
        out |= options
        if "anisotropy" in options:
            try:
                arguments["anisotropy"] = Anisotropy(**options["anisotropy"])
            except InputError as err:
                table.refuse(err, (table, "anisotropy"))
    table.finish(f" for kind = {_toml_value(kind)}")
    try:
        flow = cls(**({k: v for k, v in out.items() if k != "kind"} | arguments))
    except InputError as err:
        table.refuse(err)
    return out, flow


def _resolve_redistribution(
    table: _Table, nodes: int
) -> tuple[dict[str, Any], Redistribution | TangentialVelocity | Literal["auto"] | None]:
    data = table.data if isinstance(table.data, dict) else {}
    inferred = "prescribed" if "alpha" in data else ("mikula-sevcovic" if set(data) - {"kind"} else "auto")
    kind = table.get("kind", _choice(REDISTRIBUTION_KINDS, "redistribution kind"), inferred)
    out: dict[str, Any] = {"kind": kind}
    redistribution: Redistribution | TangentialVelocity | Literal["auto"] | None = None
    if kind == "auto":
        redistribution = "auto"
    if kind == "mikula-sevcovic":
        omega = table.get("omega", _number(0.0), None)
        given = {w: table.get(w, _number(0.0), None) for w in _WEIGHTS}
        weights = {k: v for k, v in given.items() if v is not None}
        max_speed = table.get("max_speed", _number(0.0, strict=True), None)
        try:
            redistribution = Redistribution(omega, max_speed=max_speed, **weights)
        except InputError as err:
            # Each weight is checked above: what Redistribution refuses is omega given with kappa1.
            table.refuse(err, (table, "omega"), (table, "kappa1"))
        out |= dict(zip(_WEIGHTS, redistribution.weights, strict=True))
        if max_speed is not None:
            out["max_speed"] = max_speed
    elif kind == "prescribed":
        alpha = table.get("alpha", _number_or_expression())
        out["alpha"] = alpha
        redistribution = TangentialVelocity(AlphaExpression(alpha) if isinstance(alpha, str) else alpha)
        try:
            redistribution.values(nodes)
        except InputError as err:
            table.fail("alpha", str(err))
    table.finish(f" for kind = {_toml_value(kind)}")
    return out, redistribution


def _resolve_solver(table: _Table, flow_kind: str, region: bool = False) -> dict[str, Any]:
    d = _EVOLVE_DEFAULTS
    scheme_default = DEFAULT_SCHEME if flow_kind == "curvature" else None
    scheme_check = _choice(SCHEMES, "scheme") if flow_kind == "curvature" else _string()
    out = {
        "scheme": table.get("scheme", scheme_check, scheme_default),
        "dt": table.get("dt", _number(0.0, strict=True), None),
        "t_end": table.get("t_end", _number(0.0)),
        "save_every": table.get("save_every", _integer(1, MAX_STEPS), d["save_every"]),
        "save_at": table.get("save_at", _number_list(), None),
    }
    # Without dt the run is adaptive, to rtol and atol (evolve refuses them beside a dt).
    for name in ("rtol", "atol"):
        value = table.get(name, _number(0.0, strict=True), None)
        if value is not None and out["dt"] is not None:
            problem = f"{name} sizes adaptive steps, which dt = {out['dt']:g} fixes: give one or the other"
            table.fail(name, problem, "dt")
        out[name] = value if value is not None or out["dt"] is not None else _EVOLVE_STEP_DEFAULTS[name]
    # As the core counts (an overflow is inf, never an error).
    if out["dt"] is not None and out["t_end"] / out["dt"] > MAX_STEPS:
        table.fail(
            "dt",
            f"t_end / dt = {out['t_end'] / out['dt']:.3g} steps, more than a run may take "
            f"({MAX_STEPS:.0e}): choose a larger dt or a smaller t_end",
            "t_end",
        )
    out |= _resolve_region_solver(table, flow_kind, region)
    # The stopping rule, of any flow; only where given (a run without it resolves as it always did).
    if "stationary" in table.data:
        out["stationary"] = table.get("stationary", _STATIONARY)
    table.asked.append("stationary")
    if flow_kind != "curvature":
        # The iterations below belong to the curvature schemes; another flow has its own options in [flow].
        table.finish(f" with [flow] kind = {_toml_value(flow_kind)}, whose own options are in [flow]")
        return out
    out |= {
        # An adaptive run derives its iterations' rule from rtol and atol (evolve refuses a tol).
        "tol": table.get("tol", _number(0.0, strict=True), d["tol"] if out["dt"] is not None else None),
        "max_iter": table.get("max_iter", _integer(2, MAX_COUNT), d["max_iter"]),
        "initial_guess": table.get("initial_guess", _string(), d["initial_guess"]),
        "condition": table.get("condition", _string(), d["condition"]),
    }
    if region or "crossing" in table.data:
        out["crossing"] = table.get("crossing", _choice(CROSSINGS, "crossing"), d["crossing"])
    table.asked.append("crossing")
    table.finish()
    return out


CROSSINGS: tuple[str, ...] = ("raise", "ignore")
"""``[solver] crossing``: what a fold of the polygon does, :func:`curveflow.evolve`'s ``crossing``
(``"ignore"`` for a region under a pure force, whose shocks fold and whose topology removes the folds)."""

_REGION_SOLVER_KEYS = ("topology", "contact", "threads")


def _resolve_region_solver(table: _Table, flow_kind: str, region: bool) -> dict[str, Any]:
    """``topology``, ``contact`` and ``threads``: with their defaults in a region run of a curvature
    flow, else only where given (a run of one curve resolves as it always did; a topology other
    than ``"off"`` makes it a region run)."""
    defaults: dict[str, Any] = (
        {"topology": "on", "contact": DEFAULT_CONTACT, "threads": None}
        if region and flow_kind == "curvature"
        else {"threads": None}
        if region
        else {}
    )
    checks = {
        "topology": _choice(TOPOLOGIES, "topology"),
        "contact": _number(0.0, strict=True),
        "threads": _integer(1, MAX_COUNT),
    }
    out: dict[str, Any] = {}
    for key in _REGION_SOLVER_KEYS:
        if key in table.data or key in defaults:
            out[key] = table.get(key, checks[key], defaults.get(key))
    table.asked += list(_REGION_SOLVER_KEYS)
    if out.get("contact") is not None and out["contact"] > 1.0:
        table.fail("contact", "the contact distance is a fraction of the node spacing, in (0, 1]")
    return out


def _stationary() -> _Check:
    """``[solver] stationary = { window = ..., tol = ... }``: :func:`evolve`'s ``stationary``, both
    numbers > 0, no other keys."""
    positive = _number(0.0, strict=True)

    def parse(value: Any) -> dict[str, float]:
        if not isinstance(value, dict) or set(value) != {"window", "tol"}:
            raise _BadValueError("expected a table { window = ..., tol = ... } (time, length per unit time)")
        try:
            return {key: positive.parse(value[key]) for key in ("window", "tol")}
        except _BadValueError as bad:
            raise _BadValueError(f"window and tol: {bad}") from None

    return _Check("{ window = ..., tol = ... }", parse)


_STATIONARY = _stationary()


def _evolve_options(solver: Mapping[str, Any]) -> EvolveOptions:
    """The ``[solver]`` table as :func:`evolve`'s keywords (``None`` is "not given" there too; a flow
    without iterations has no such keys)."""
    options = EvolveOptions(
        scheme=solver["scheme"],
        dt=solver["dt"],
        rtol=solver.get("rtol"),
        atol=solver.get("atol"),
        t_end=solver["t_end"],
        save_every=solver["save_every"],
        save_at=solver.get("save_at"),
        tol=solver.get("tol"),
        max_iter=solver.get("max_iter"),
        initial_guess=solver.get("initial_guess"),
        condition=solver.get("condition"),
    )
    # A region run's keys, where the table has them (a run of one curve resolves without them).
    if "crossing" in solver:
        options["crossing"] = solver["crossing"]
    if "topology" in solver:
        options["topology"] = solver["topology"]
    if "contact" in solver:
        options["contact"] = solver["contact"]
    if "threads" in solver:
        options["threads"] = solver["threads"]
    if "stationary" in solver:
        options["stationary"] = (solver["stationary"]["window"], solver["stationary"]["tol"])
    return options


def _resolve_output(table: _Table, name: str) -> dict[str, Any]:
    out = {
        "dir": str(Path(table.get("dir", _path(), "curveflow-out")).resolve()),
        "name": table.get("name", _file_name(), name),
        "formats": table.get("formats", _choices(list(OUTPUT_FORMATS), "format"), list(_DEFAULT_FORMATS)),
        "snapshots": table.get("snapshots", _STATES_DRAWN, _PLOT_DEFAULTS["snapshots"]),
        "fps": table.get("fps", _COUNT, _PLOT_DEFAULTS["fps"]),
        "frames": table.get("frames", _STATES_DRAWN, _PLOT_DEFAULTS["frames"]),
        "max_saved_mb": table.get("max_saved_mb", _number(0.0, strict=True), float(MAX_SAVED_MB)),
        "store": table.get("store", _boolean(), False),
    }
    table.finish()
    longest = max(_output_files(out), key=lambda p: len(os.fsencode(p.name)))
    limit = _name_max(Path(out["dir"]))
    if len(os.fsencode(longest.name)) > limit:
        table.fail(
            "name",
            f"the longest output file name, {_cut(longest.name)}, is {len(os.fsencode(longest.name))} bytes, "
            f"more than the {limit} that the file system of [output] dir takes: choose a shorter name",
        )
    formats = set(out["formats"])
    try:
        if formats & {"png", "gif", "mp4"}:
            require("matplotlib", extra="plot", purpose="writing pictures")
        if "netcdf" in formats:
            require("xarray", extra="io", purpose="writing netCDF")
            require("netCDF4", extra="io", purpose="writing netCDF")
        if "mp4" in formats:
            from matplotlib import animation

            if not animation.writers.is_available("ffmpeg"):
                table.fail("formats", "mp4 needs ffmpeg, which is not on PATH (gif needs nothing more)")
    except ImportError as err:
        table.fail("formats", str(err))
    return out


def _output_path(output: Mapping[str, Any], fmt: str, k: int = 0) -> Path:
    """The ``k``-th file of format ``fmt`` that the ``[output]`` table ``output`` asks for."""
    return Path(output["dir"]) / f"{output['name']}{OUTPUT_FORMATS[fmt][k]}"


def _output_files(output: Mapping[str, Any]) -> list[Path]:
    """Every file that the ``[output]`` table ``output`` asks for (the store first)."""
    store = [] if (path := store_path(output)) is None else [path]
    return store + [
        _output_path(output, fmt, k) for fmt in output["formats"] for k in range(len(OUTPUT_FORMATS[fmt]))
    ]


STORE_SUFFIX = "-store.nc"
"""The name of a run's store (``[output] store = true``) after its ``[output] name``."""


def store_path(output: Mapping[str, Any]) -> Path | None:
    """The store that ``[output] store = true`` streams the run to, or ``None``."""
    return Path(output["dir"]) / f"{output['name']}{STORE_SUFFIX}" if output.get("store") else None


_NAME_MAX = 255
"""The longest file name (in bytes) where the file system does not say: that of every common one."""


def _name_max(folder: Path) -> int:
    """The longest file name (in bytes) that the file system of ``folder`` (or of its nearest
    existing parent, as the folder is made only when the run starts) takes."""
    for existing in (folder, *folder.parents):
        try:
            if existing.is_dir():
                limit = os.pathconf(existing, "PC_NAME_MAX") if hasattr(os, "pathconf") else -1
                return limit if limit > 0 else _NAME_MAX
        except (OSError, ValueError):
            return _NAME_MAX
    return _NAME_MAX


@dataclass(frozen=True)
class RunResult:
    """What :func:`execute` did: the solution (partial after a breakdown), the files, the breakdown."""

    solution: Solution | RegionSolution | None
    files: list[Path]
    error: BreakdownError | None = None


def _prepare_directory(spec: RunSpec) -> Path:
    """Makes the output folder and checks that each output file can be written there, so that a
    run never computes for hours only to fail at its first file (an existing file is opened for
    appending, which leaves it as it is; a new one is made and removed)."""
    folder = Path(spec.output["dir"])
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as err:
        reason = err.strerror or str(err)
        raise RunFileError(
            f"[output] dir = {_toml_value(str(folder))}: cannot write there: {reason}"
        ) from None
    for path in _output_files(spec.output):
        try:
            existed = path.exists()
            with path.open("ab"):
                pass
            if not existed:
                path.unlink()
        except OSError as err:
            reason = err.strerror or str(err)
            raise RunFileError(
                f"[output] name = {_brief(spec.output['name'])}: cannot write {path}: {reason}; "
                "choose another [output] name or dir"
            ) from None
    return folder


def execute(
    spec: RunSpec,
    *,
    callback: Callable[[StepInfo], object] | None = None,
    writing: Callable[[str], object] | None = None,
    resume: bool = False,
) -> RunResult:
    """Runs ``spec`` and writes its outputs; a breakdown still writes everything computed up to it,
    and so does an interrupt (Ctrl-C), whose :class:`~curveflow.RunInterrupted` then goes on with the files
    written as its ``files`` (and any that could not be written as its ``failures``). An output that
    cannot be written raises :class:`~curveflow.OutputError` after the others are written, with the
    run as its ``solution`` and the run's breakdown, if any, as its ``__cause__``.

    The output directory is created (and checked to be writable) before the run starts.
    ``callback`` is :func:`~curveflow.evolve`'s; ``writing`` is :func:`write_outputs`'. With
    ``[output] store = true`` the states stream to the store (replaced, as every output is), and
    ``resume`` continues the run in the store a run of this file left (stopped or killed).
    """
    store = store_path(spec.output)
    if resume and spec.is_region:
        raise RunFileError(
            f"{spec.source}: --resume continues a stored run of one curve; a region run has no store "
            "(it is kept in memory and run in one call): run it again without --resume"
        )
    if resume and (store is None or not store.exists()):
        raise RunFileError(
            "--resume continues the store of an earlier run of this file: "
            + ("set [output] store = true" if store is None else f"{store} does not exist")
        )
    _prepare_directory(spec)
    error: BreakdownError | None = None
    try:
        solution: Solution | RegionSolution | None = evolve(
            spec.curve,
            spec.flow,
            redistribution=spec.redistribution,
            callback=callback,
            store=store,
            overwrite=True,
            resume=store if resume else None,
            **spec.evolve_options,
        )
    except BreakdownError as err:
        solution, error = err.solution, err
    except RunInterrupted as interrupt:
        # Still the interrupt, whatever the writing does: Ctrl-C must end the program as such.
        if interrupt.solution is not None and len(interrupt.solution):
            try:
                interrupt.files = write_outputs(interrupt.solution, spec.output, writing=writing)
            except OutputError as err:
                interrupt.files, interrupt.failures = err.files, err.failures
        raise
    kept = [] if store is None else [store]
    if solution is None or not len(solution):
        return RunResult(solution, kept, error)
    try:
        files = write_outputs(solution, spec.output, writing=writing)
    except OutputError as err:
        err.solution = solution
        err.files = kept + err.files
        raise err from error
    return RunResult(solution, kept + files, error)


_WRITE_FAILURES = (OSError, RuntimeError, subprocess.SubprocessError)
"""How the writers report a file they could not write: the file system (``OSError``), netCDF4
(``RuntimeError``) and the ffmpeg that matplotlib runs for MP4 (``SubprocessError``)."""


def _reason(err: BaseException) -> str:
    if isinstance(err, OSError) and err.strerror:
        return err.strerror
    return f"{type(err).__name__}: {err}" if str(err) else type(err).__name__


def write_outputs(
    solution: Solution | RegionSolution,
    output: Mapping[str, Any],
    *,
    writing: Callable[[str], object] | None = None,
) -> list[Path]:
    """Writes ``solution`` in each of ``output["formats"]`` into ``output["dir"]``, pictures last;
    ``writing`` is called with each file's name before it is written (the command's progress bar).

    A file that cannot be written does not stop the others: an :class:`~curveflow.OutputError`
    then names each that failed (removed, so that no cut-off or stale file is left) and lists
    those written. Ctrl-C while writing removes the file being written and raises
    :class:`~curveflow.RunInterrupted` with the files written before it.
    """
    writers = (
        _region_writers(solution, output)
        if isinstance(solution, RegionSolution)
        else _curve_writers(solution, output)
    )
    files: list[Path] = []
    failures: list[tuple[Path, str]] = []
    for target, write in writers:
        try:
            if writing is not None:
                writing(target.name)
            files.append(write(target))
        except _WRITE_FAILURES as err:
            failures.append((target, _reason(err)))
            _remove_unfinished(target)
        except KeyboardInterrupt:
            # Ctrl-C while a file is written: that file goes as a failed one does, and the
            # interrupt names what was written before it.
            _remove_unfinished(target)
            interrupt = RunInterrupted(solution)
            interrupt.files, interrupt.failures = files, failures
            raise interrupt from None
    if failures:
        raise OutputError(failures, files)
    return files


def _curve_writers(
    solution: Solution, output: Mapping[str, Any]
) -> list[tuple[Path, Callable[[Path], Path]]]:
    """The writers of a run of one curve, data first, pictures last."""
    formats = output["formats"]

    def path(fmt: str, k: int = 0) -> Path:
        return _output_path(output, fmt, k)

    writers: list[tuple[Path, Callable[[Path], Path]]] = []
    for fmt in ("npz", "csv", "geojson", "svg", "netcdf"):
        if fmt in formats:
            writers.append((path(fmt), partial(io.write_solution, solution, format=fmt)))
    if "png" in formats:
        snapshots = output["snapshots"]
        writers.append((path("png"), partial(plot.write_snapshots, solution, snapshots=snapshots)))
        writers.append((path("png", 1), partial(plot.write_diagnostics, solution)))
    for fmt in ("gif", "mp4"):
        if fmt in formats:
            frames = {"fps": output["fps"], "frames": output["frames"]}
            writers.append((path(fmt), partial(plot.animate, solution, **frames)))
    return writers


def _region_writers(
    solution: RegionSolution, output: Mapping[str, Any]
) -> list[tuple[Path, Callable[[Path], Path]]]:
    """The writers of a region run, in the order of a curve's: data (:meth:`RegionSolution.write`),
    then the snapshots and diagnostics, then the animations."""
    formats = output["formats"]
    writers: list[tuple[Path, Callable[[Path], Path]]] = [
        (_output_path(output, fmt), partial(solution.write, format="nc" if fmt == "netcdf" else fmt))
        for fmt in ("npz", "csv", "geojson", "svg", "netcdf")
        if fmt in formats
    ]
    if "png" in formats:
        snapshots = output["snapshots"]
        writers.append(
            (_output_path(output, "png"), partial(plot.write_region_snapshots, solution, snapshots=snapshots))
        )
        writers.append((_output_path(output, "png", 1), partial(plot.write_region_diagnostics, solution)))
    for fmt in ("gif", "mp4"):
        if fmt in formats:
            frames = {"fps": output["fps"], "frames": output["frames"]}
            writers.append((_output_path(output, fmt), partial(solution.animate, **frames)))
    return writers


def _remove_unfinished(target: Path) -> None:
    """Removes an output whose writing failed: a cut-off (or an earlier run's) file would read
    back as this run. A link or a device is not ours to remove."""
    if target.is_file() and not target.is_symlink():
        with contextlib.suppress(OSError):
            target.unlink()
