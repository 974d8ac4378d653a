"""Built-in test curves of the papers (the nodes come from the Rust core, shared with its tests).

>>> import curveflow as cf
>>> cf.shapes.circle(4).xy.round(12).tolist()
[[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [-0.0, -1.0]]
"""

from __future__ import annotations

from curveflow import _core
from curveflow._checks import nodes, real
from curveflow.curve import Curve

__all__ = ["by_name", "circle", "ellipse", "figure_eight", "nonconvex", "nonuniform_circle", "quatrefoil"]


def by_name(name: str, n: int, **params: float) -> Curve:
    """Builds a built-in shape by name (``curveflow shapes`` lists them with their parameters)."""
    from curveflow.errors import InvalidParameterError

    spec = dict(_core.shape_catalog())
    if name not in spec:
        raise InvalidParameterError(f"unknown shape {name!r}: choose one of {', '.join(spec)}")
    names = [p for p, _ in spec[name][0]]
    unknown = set(params) - set(names)
    if unknown:
        allowed = ", ".join(names) or "none"
        raise InvalidParameterError(
            f"shape {name!r} has no parameter {sorted(unknown)[0]!r} (its parameters: {allowed})"
        )
    values = [real(p, params.get(p, default)) for p, default in spec[name][0]]
    x, y = _core.shape(name, nodes("n", n), values)
    return Curve.from_xy(x, y)


def circle(n: int, radius: float = 1.0) -> Curve:
    """Uniformly discretised circle (4.1) of paper 1."""
    return by_name("circle", n, radius=radius)


def nonuniform_circle(n: int, radius: float = 1.0, amplitude: float = 0.125) -> Curve:
    """Circle with nodes at angles ``z + amplitude·sin 2z`` (4.2) of paper 1."""
    return by_name("nonuniform_circle", n, radius=radius, amplitude=amplitude)


def ellipse(n: int, a: float = 2.0, b: float = 1.0) -> Curve:
    """Ellipse ``(a cos z, b sin z)`` (4.14)."""
    return by_name("ellipse", n, a=a, b=b)


def nonconvex(n: int) -> Curve:
    """The nonconvex curve (4.15) of paper 1."""
    return by_name("nonconvex", n)


def quatrefoil(n: int) -> Curve:
    """The quatrefoil ``x + iy = (e^{3iz} + e^{−iz})/2`` of Figure 5.3 of paper 2: the four-leaf rose
    ``ρ = cos 2φ``, rotation index 3."""
    return by_name("quatrefoil", n)


def figure_eight(n: int, scale: float = 1.35) -> Curve:
    """The Lissajous figure-eight ``scale·(cos z, sin 2z)`` of Figure 5.4 of paper 2: rotation index 0,
    zero signed area."""
    return by_name("figure_eight", n, scale=scale)
