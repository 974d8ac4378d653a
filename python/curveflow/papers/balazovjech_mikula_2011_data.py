"""Tables 4.1-4.14 of Balažovjech & Mikula (2011), transcribed as printed.

Source: M. Balažovjech, K. Mikula, "A higher order scheme for a tangentially stabilized plane curve shortening
flow with a driving force", SIAM J. Sci. Comput. 33(5), 2011, DOI 10.1137/100795309.

Every number of every table is given exactly as typeset (same digits; only the exponent notation is
normalised, e.g. the printed ``9.400042e-003`` is ``9.400042e-3``, ``1.0000e-0`` is ``1.0000e0`` and
``1.027939e + 3`` is ``1.027939e3``). An empty cell (the EOC of the first row) is ``None``; a word printed
instead of a number is kept as a string (Table 4.12, n = 50: ``"crash"``). Nothing is rounded or corrected
here: known misprints and the inferred run parameters are described in each table's ``setup["note"]`` (after
``shared/papers/NOTES.md``).

Keys of ``setup`` (all tables of this paper carry the same keys; Table 4.11 adds ``a``, ``b``, Table 4.14
``n``, Tables 4.8 and 4.9 ``initial_distribution``):

- ``scheme``: ``"explicit"`` (3.1), ``"semi_implicit"`` (3.4), ``"fully_implicit"`` (3.7) or
  ``"higher_order"`` (3.13).
- ``flow``: ``"curvature"`` (alpha = f = 0), ``"tangential"`` (4.10), ``"force"`` (4.16) or ``"general"``
  (1.4).
- ``curve``: ``"circle"`` ((4.1), and (4.2) for the nonuniform columns), ``"ellipse"`` (4.14) or
  ``"nonconvex"`` (4.15).
- ``eps``, ``force``: epsilon and the constant f of (1.2).
- ``alpha``: a prescribed tangential velocity, a number or a formula in the node index ``i`` as a string;
  ``None`` where alpha is computed from the redistribution (2.2).
- ``redistribution``: ``None`` or ``"(2.2)"`` (alpha from (2.2), with the sign of NOTES item 2); ``omega``:
  the relaxation parameter of (2.2), ``None`` without redistribution.
- ``t_end``: the final time T; ``radius``: the initial radius of the circle (``None`` for other curves).
- ``nonuniform_amplitude``: the amplitude in (4.2) used by the nonuniform columns (``None`` if there are
  none).
- ``tol``: the stopping tolerance of the semi-implicit iterations (unused by the explicit and semi-implicit
  schemes).
- ``quantity``: the measured quantity (a tuple where a table reports several); ``reference``: the exact
  solution the error is measured against; ``note``: what NOTES.md says about the table.

Where a value differs between the column groups of one table it is a dict keyed by the column-name prefix
(e.g. Table 4.7 ``nonuniform_amplitude``, Table 4.11 ``alpha``, Table 4.12 ``redistribution``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PrintedTable:
    """One table as printed in the paper.

    Values exactly as typeset, None where a cell is empty or not a number.
    """

    number: str  # "4.1"
    caption: str  # the paper's caption, verbatim (cleaned of LaTeX)
    setup: dict[str, object]  # run parameters needed to recompute it
    columns: tuple[str, ...]  # snake_case column names, first the keys (e.g. "n", "dt"), then values
    rows: tuple[tuple[object, ...], ...]


_CIRCLE_RADIUS = "sqrt(1 - 2*t)"
_DISCRETE_AREA = "A0 - 2*pi*t, A0 the fourth-order area (4.7) of the discrete initial curve"

TABLE_4_1 = PrintedTable(
    number="4.1",
    caption=(
        "Numerical errors in radius and EOC for the shrinking unit circle with initial uniform and "
        "nonuniform distribution of grid points using the explicit forward Euler scheme."
    ),
    setup={
        "scheme": "explicit",
        "flow": "curvature",
        "curve": "circle",
        "eps": 1.0,
        "force": 0.0,
        "alpha": 0.0,
        "redistribution": None,
        "omega": None,
        "t_end": 0.1,
        "radius": 1.0,
        "nonuniform_amplitude": 0.2,
        "tol": 1e-8,
        "quantity": "radius",
        "reference": _CIRCLE_RADIUS,
        "note": (
            "The nonuniform circle (4.2) uses amplitude 0.2 here, not the printed 0.125 (NOTES item 9). The "
            "n = 160 row (dt = 6.25e-3) is the unstable explicit run ('the stability of the explicit scheme "
            "is broken'): it blows up from round-off and cannot be matched digit for digit. The paper's code "
            "computed on through the crossed nodes; so does the reproduction (crossing='ignore'), marking "
            "the cells unstable and asserting their order of magnitude (NOTES item 18)."
        ),
    },
    columns=(
        "n",
        "dt",
        "uniform_radius_error",
        "uniform_radius_eoc",
        "nonuniform_radius_error",
        "nonuniform_radius_eoc",
    ),
    rows=(
        (10, 1.0000e-1, 4.381071e-3, None, 4.383950e-3, None),
        (20, 5.0000e-2, 1.764560e-3, 1.31197, 1.764033e-3, 1.31335),
        (40, 2.5000e-2, 7.671827e-4, 1.20166, 7.670978e-4, 1.20139),
        (80, 1.2500e-2, 3.537897e-4, 1.11667, 3.537790e-4, 1.11656),
        (160, 6.2500e-3, 4.016483e-2, -6.8268, 7.064467e-2, -7.6415),
    ),
)

TABLE_4_2 = PrintedTable(
    number="4.2",
    caption=(
        "Numerical errors in area and EOC for the shrinking unit circle with initial uniform and nonuniform "
        "distribution of grid points using the explicit forward Euler scheme."
    ),
    setup={
        "scheme": "explicit",
        "flow": "curvature",
        "curve": "circle",
        "eps": 1.0,
        "force": 0.0,
        "alpha": 0.0,
        "redistribution": None,
        "omega": None,
        "t_end": 0.1,
        "radius": 1.0,
        "nonuniform_amplitude": 0.125,
        "tol": 1e-8,
        "quantity": "area",
        "reference": _DISCRETE_AREA,
        "note": (
            "Nonuniform amplitude 0.125 as printed in (4.2) (NOTES item 9). The area is the fourth-order "
            "area (4.7): quartic Lagrange interpolation by node index (NOTES item 10); the reference is A0 - "
            "2*pi*t with A0 the fourth-order area of the discrete initial curve (NOTES item 11). The n = 160 "
            "row (uniform error printed as 3.117283, without exponent, as its EOC confirms) is the unstable "
            "explicit run, computed on through the crossed nodes and marked unstable (NOTES item 18)."
        ),
    },
    columns=(
        "n",
        "dt",
        "uniform_area_error",
        "uniform_area_eoc",
        "nonuniform_area_error",
        "nonuniform_area_eoc",
    ),
    rows=(
        (10, 1.0000e-1, 9.732858e-3, None, 9.603329e-3, None),
        (20, 5.0000e-2, 4.094604e-3, 1.24914, 4.079461e-3, 1.23516),
        (40, 2.5000e-2, 1.810195e-3, 1.17758, 1.809878e-3, 1.17249),
        (80, 1.2500e-2, 8.424295e-4, 1.10352, 8.424245e-4, 1.10327),
        (160, 6.2500e-3, 3.117283, -11.8534, 3.392940e-2, -5.33184),
    ),
)

TABLE_4_3 = PrintedTable(
    number="4.3",
    caption=(
        "Numerical errors in radius and EOC for the shrinking unit circle with initial uniform and "
        "nonuniform distribution of grid points using the semi-implicit backward Euler scheme."
    ),
    setup={
        "scheme": "semi_implicit",
        "flow": "curvature",
        "curve": "circle",
        "eps": 1.0,
        "force": 0.0,
        "alpha": 0.0,
        "redistribution": None,
        "omega": None,
        "t_end": 0.1,
        "radius": 1.0,
        "nonuniform_amplitude": 0.2,
        "tol": 1e-8,
        "quantity": "radius",
        "reference": _CIRCLE_RADIUS,
        "note": "The nonuniform circle (4.2) uses amplitude 0.2 here, not the printed 0.125 (NOTES item 9).",
    },
    columns=(
        "n",
        "dt",
        "uniform_radius_error",
        "uniform_radius_eoc",
        "nonuniform_radius_error",
        "nonuniform_radius_eoc",
    ),
    rows=(
        (10, 1.0000e-1, 1.152790e-2, None, 1.153664e-2, None),
        (20, 5.0000e-2, 4.929176e-3, 1.22571, 4.928358e-3, 1.22704),
        (40, 2.5000e-2, 2.217582e-3, 1.15235, 2.217372e-3, 1.15225),
        (80, 1.2500e-2, 1.041443e-3, 1.09040, 1.041413e-3, 1.09030),
        (160, 6.2500e-3, 5.031165e-4, 1.04961, 5.031127e-4, 1.04958),
        (320, 3.1250e-3, 2.470558e-4, 1.02605, 2.470553e-4, 1.02604),
        (640, 1.5625e-3, 1.223893e-4, 1.01336, 1.223892e-4, 1.01335),
    ),
)

TABLE_4_4 = PrintedTable(
    number="4.4",
    caption=(
        "Numerical errors in area and EOC for the shrinking unit circle with initial uniform and nonuniform "
        "distribution of grid points using the semi-implicit backward Euler scheme."
    ),
    setup={
        "scheme": "semi_implicit",
        "flow": "curvature",
        "curve": "circle",
        "eps": 1.0,
        "force": 0.0,
        "alpha": 0.0,
        "redistribution": None,
        "omega": None,
        "t_end": 0.1,
        "radius": 1.0,
        "nonuniform_amplitude": 0.125,
        "tol": 1e-8,
        "quantity": "area",
        "reference": _DISCRETE_AREA,
        "note": (
            "Nonuniform amplitude 0.125 as printed in (4.2) (NOTES item 9). Fourth-order area (4.7) by node "
            "index (NOTES item 10); reference A0 - 2*pi*t with the discrete initial A0 (NOTES item 11)."
        ),
    },
    columns=(
        "n",
        "dt",
        "uniform_area_error",
        "uniform_area_eoc",
        "nonuniform_area_error",
        "nonuniform_area_eoc",
    ),
    rows=(
        (10, 1.0000e-1, 2.608902e-2, None, 2.590877e-2, None),
        (20, 5.0000e-2, 1.146247e-2, 1.18652, 1.144595e-2, 1.17860),
        (40, 2.5000e-2, 5.235098e-3, 1.13063, 5.234727e-3, 1.12865),
        (80, 1.2500e-2, 2.480186e-3, 1.07777, 2.480179e-3, 1.07767),
        (160, 6.2500e-3, 1.203856e-3, 1.04279, 1.203856e-3, 1.04278),
        (320, 3.1250e-3, 5.926125e-4, 1.02250, 5.926125e-4, 1.02250),
        (640, 1.5625e-3, 2.939439e-4, 1.01155, 2.939439e-4, 1.01155),
    ),
)

TABLE_4_5 = PrintedTable(
    number="4.5",
    caption=(
        "Numerical errors in radius and EOC for the shrinking unit circle with initial uniform and "
        "nonuniform distribution of grid points using the fully implicit backward Euler scheme."
    ),
    setup={
        "scheme": "fully_implicit",
        "flow": "curvature",
        "curve": "circle",
        "eps": 1.0,
        "force": 0.0,
        "alpha": 0.0,
        "redistribution": None,
        "omega": None,
        "t_end": 0.1,
        "radius": 1.0,
        "nonuniform_amplitude": 0.2,
        "tol": 1e-8,
        "quantity": "radius",
        "reference": _CIRCLE_RADIUS,
        "note": (
            "The nonuniform circle (4.2) uses amplitude 0.2 here, not the printed 0.125 (NOTES item 9). "
            "Iterations stop when |L^{m(l)} - L^{m(l+1)}| <= TOL, followed by one more linear solve whose "
            "result is accepted (NOTES item 7); norm weights use h^{m(l)} of the last system (NOTES item 8)."
        ),
    },
    columns=(
        "n",
        "dt",
        "uniform_radius_error",
        "uniform_radius_eoc",
        "nonuniform_radius_error",
        "nonuniform_radius_eoc",
    ),
    rows=(
        (10, 1.0000e-1, 5.279112e-3, None, 5.283129e-3, None),
        (20, 5.0000e-2, 1.928786e-3, 1.4526, 1.928205e-3, 1.45413),
        (40, 2.5000e-2, 8.011272e-4, 1.26759, 8.010384e-4, 1.26732),
        (80, 1.2500e-2, 3.614162e-4, 1.14837, 3.614053e-4, 1.14825),
        (160, 6.2500e-3, 1.711187e-4, 1.07866, 1.711174e-4, 1.07863),
        (320, 3.1250e-3, 8.318585e-5, 1.04059, 8.318569e-5, 1.04058),
        (640, 1.5625e-3, 4.100247e-5, 1.02063, 4.100245e-5, 1.02063),
    ),
)

TABLE_4_6 = PrintedTable(
    number="4.6",
    caption=(
        "Numerical errors in area and EOC for the shrinking unit circle with initial uniform and nonuniform "
        "distribution of grid points using the fully implicit backward Euler scheme."
    ),
    setup={
        "scheme": "fully_implicit",
        "flow": "curvature",
        "curve": "circle",
        "eps": 1.0,
        "force": 0.0,
        "alpha": 0.0,
        "redistribution": None,
        "omega": None,
        "t_end": 0.1,
        "radius": 1.0,
        "nonuniform_amplitude": 0.125,
        "tol": 1e-8,
        "quantity": "area",
        "reference": _DISCRETE_AREA,
        "note": (
            "Nonuniform amplitude 0.125 as printed in (4.2) (NOTES item 9). Fourth-order area (4.7) by node "
            "index (NOTES item 10); reference A0 - 2*pi*t with the discrete initial A0 (NOTES item 11). "
            "Iteration stopping rule of NOTES item 7."
        ),
    },
    columns=(
        "n",
        "dt",
        "uniform_area_error",
        "uniform_area_eoc",
        "nonuniform_area_error",
        "nonuniform_area_eoc",
    ),
    rows=(
        (10, 1.0000e-1, 1.284441e-2, None, 1.301909e-2, None),
        (20, 5.0000e-2, 4.608831e-3, 1.47867, 4.625566e-3, 1.49293),
        (40, 2.5000e-2, 1.917708e-3, 1.26502, 1.918053e-3, 1.26999),
        (80, 1.2500e-2, 8.668743e-4, 1.14549, 8.668799e-4, 1.14574),
        (160, 6.2500e-3, 4.109380e-4, 1.07690, 4.109381e-4, 1.07691),
        (320, 3.1250e-3, 1.999022e-4, 1.03963, 1.999022e-4, 1.03963),
        (640, 1.5625e-3, 9.856638e-5, 1.02013, 9.856638e-5, 1.02013),
    ),
)

TABLE_4_7 = PrintedTable(
    number="4.7",
    caption=(
        "Numerical errors in radius, area, and EOC for the shrinking unit circle with initial uniform and "
        "nonuniform distribution of grid points using the higher order scheme."
    ),
    setup={
        "scheme": "higher_order",
        "flow": "curvature",
        "curve": "circle",
        "eps": 1.0,
        "force": 0.0,
        "alpha": 0.0,
        "redistribution": None,
        "omega": None,
        "t_end": 0.1,
        "radius": 1.0,
        "nonuniform_amplitude": {"nonuniform_radius": 0.2, "nonuniform_area": 0.125},
        "tol": 1e-8,
        "quantity": ("radius", "area"),
        "reference": {
            "uniform_radius": _CIRCLE_RADIUS,
            "nonuniform_radius": _CIRCLE_RADIUS,
            "nonuniform_area": "pi - 2*pi*t (exact, not the discrete A0)",
        },
        "note": (
            "Merged header: 'Uniform initial' covers only the uniform radius column, 'Nonuniform initial "
            "distribution' the nonuniform radius and area columns; the uniform radius error has no EOC "
            "(machine precision, Theorem 3.1). Amplitude 0.2 for the nonuniform radius, 0.125 for the area "
            "(NOTES item 9); reference area the exact pi - 2*pi*t (NOTES item 11). The iteration stopping "
            "rule of NOTES item 7 matters here: accepting r^{m(l+1)} directly makes the uniform column "
            "9-400x too large. Round-off rows: the uniform radius beyond n = 80 and the area for n >= 320 "
            "sit at the tolerance/round-off floor; assert their order of magnitude, not their digits (NOTES "
            "item 18)."
        ),
    },
    columns=(
        "n",
        "dt",
        "uniform_radius_error",
        "nonuniform_radius_error",
        "nonuniform_radius_eoc",
        "nonuniform_area_error",
        "nonuniform_area_eoc",
    ),
    rows=(
        (10, 1.0000e-1, 1.563145e-11, 1.550446e-5, None, 1.783068e-3, None),
        (20, 5.0000e-2, 2.175665e-12, 1.060490e-6, 3.86988, 1.116485e-4, 3.99733),
        (40, 2.5000e-2, 6.527264e-13, 6.192806e-8, 4.09799, 2.445996e-6, 5.5124),
        (80, 1.2500e-2, 3.411833e-13, 3.630243e-9, 4.09246, 4.187014e-8, 5.86836),
        (160, 6.2500e-3, 5.330244e-14, 2.178424e-10, 4.05871, 6.744933e-10, 5.95597),
        (320, 3.1250e-3, 2.268496e-14, 1.332024e-11, 4.03159, 1.340712e-11, 5.65273),
        (640, 1.5625e-3, 1.020198e-15, 8.228928e-13, 4.01677, 2.955194e-12, 2.18167),
    ),
)

TABLE_4_8 = PrintedTable(
    number="4.8",
    caption=(
        "Numerical error and EOC for the flow along unit circle with uniform initial distribution of grid "
        "points using the higher order scheme."
    ),
    setup={
        "scheme": "higher_order",
        "flow": "tangential",
        "curve": "circle",
        "initial_distribution": "uniform",
        "eps": 0.0,
        "force": 0.0,
        "alpha": 1.0,
        "redistribution": None,
        "omega": None,
        "t_end": 1.0,
        "radius": 1.0,
        "nonuniform_amplitude": None,
        "tol": 1e-8,
        "quantity": ("radius", "angle", "x"),
        "reference": "|r| = 1; phi_i(t) = 2*pi*i/n + alpha*t; x_i(t) = cos(2*pi*i/n + alpha*t)",
        "note": (
            "Flow (4.10) with the scheme (4.11), time interval <0, 1> as stated in the text. The angle is "
            "atan2(y, x) and its difference to phi_i(0) + alpha*t is wrapped to (-pi, pi] (NOTES item 12). "
            "The radius column sits at the round-off floor: assert its order of magnitude only (NOTES item "
            "18); the radius error has no EOC column."
        ),
    },
    columns=("n", "dt", "radius_error", "angle_error", "angle_eoc", "x_error", "x_eoc"),
    rows=(
        (10, 1.0000e0, 5.518289e-12, 2.790356e-1, None, 1.972044e-1, None),
        (20, 5.0000e-1, 3.180278e-12, 6.265233e-2, 2.15501, 4.430032e-2, 2.1543),
        (40, 2.5000e-1, 1.621349e-12, 1.405753e-2, 2.15603, 9.940152e-3, 2.15598),
        (80, 1.2500e-1, 8.149148e-13, 3.270062e-3, 2.10395, 2.312283e-3, 2.10395),
        (160, 6.2500e-2, 4.051257e-13, 7.845293e-4, 2.05942, 5.547460e-4, 2.05942),
        (320, 3.1250e-2, 2.020128e-13, 1.918685e-4, 2.03171, 1.356715e-4, 2.03171),
        (640, 1.5625e-2, 1.007069e-13, 4.742581e-5, 2.01637, 3.353511e-5, 2.01637),
    ),
)

TABLE_4_9 = PrintedTable(
    number="4.9",
    caption=(
        "Numerical errors and EOC for the flow along circle with nonuniform initial distribution of grid "
        "points using the higher order scheme."
    ),
    setup={
        "scheme": "higher_order",
        "flow": "tangential",
        "curve": "circle",
        "initial_distribution": "nonuniform",
        "eps": 0.0,
        "force": 0.0,
        "alpha": 1.0,
        "redistribution": None,
        "omega": None,
        "t_end": 1.0,
        "radius": 1.0,
        "nonuniform_amplitude": 0.2,
        "tol": 1e-8,
        "quantity": ("radius", "angle", "x"),
        "reference": (
            "|r| = 1; phi_i(t) = 2*pi*i/n + 0.2*sin(4*pi*i/n) + alpha*t; x_i(t) = cos(2*pi*i/n + "
            "0.2*sin(4*pi*i/n) + alpha*t)"
        ),
        "note": (
            "Nonuniform circle (4.2) with amplitude 0.2 (NOTES item 9; the text's exact solution also uses "
            "0.2). Time interval <0, 1> as for Table 4.8. Angle wrapped to (-pi, pi] (NOTES item 12)."
        ),
    },
    columns=("n", "dt", "radius_error", "radius_eoc", "angle_error", "angle_eoc", "x_error", "x_eoc"),
    rows=(
        (10, 1.0000e0, 1.456888e-1, None, 3.202141e-1, None, 3.054001e-1, None),
        (20, 5.0000e-1, 4.001323e-2, 1.86434, 7.347136e-2, 2.12378, 7.349559e-2, 2.05497),
        (40, 2.5000e-1, 9.964680e-3, 2.00558, 1.658118e-2, 2.14764, 1.704088e-2, 2.10866),
        (80, 1.2500e-1, 2.409864e-3, 2.04787, 3.854981e-3, 2.10475, 4.003110e-3, 2.08981),
        (160, 6.2500e-2, 5.860890e-4, 2.03976, 9.235477e-4, 2.06147, 9.623525e-4, 2.05648),
        (320, 3.1250e-2, 1.440738e-4, 2.02431, 2.256523e-4, 2.03308, 2.353923e-4, 2.03150),
        (640, 1.5625e-2, 3.568771e-5, 2.01331, 5.573524e-5, 2.01744, 5.817354e-5, 2.01663),
    ),
)

TABLE_4_10 = PrintedTable(
    number="4.10",
    caption=(
        "Numerical errors in radius and EOC for the flow along circle using nonconstant tangential velocity "
        "α(φ) = sin(φ) and the higher order scheme."
    ),
    setup={
        "scheme": "higher_order",
        "flow": "tangential",
        "curve": "circle",
        "eps": 0.0,
        "force": 0.0,
        "alpha": "sin(2*pi*i/n)",
        "redistribution": None,
        "omega": None,
        "t_end": 0.2,
        "radius": 1.0,
        "nonuniform_amplitude": 0.2,
        "tol": 1e-8,
        "quantity": "radius",
        "reference": "|r| = 1",
        "note": (
            "T = 0.2, not the time interval <0, 2> of the text (NOTES item 13). alpha_i = sin(2*pi*i/n) is "
            "fixed per node (its parameter angle), not the current polar angle. Nonuniform amplitude 0.2 "
            "(NOTES item 9)."
        ),
    },
    columns=(
        "n",
        "dt",
        "uniform_radius_error",
        "uniform_radius_eoc",
        "nonuniform_radius_error",
        "nonuniform_radius_eoc",
    ),
    rows=(
        (10, 2.000e-1, 2.353631e-3, None, 1.378267e-2, None),
        (20, 1.000e-1, 4.859034e-4, 2.27615, 3.084758e-3, 2.15963),
        (40, 5.000e-2, 1.016907e-4, 2.25648, 6.882263e-4, 2.16420),
        (80, 2.500e-2, 2.262966e-5, 2.16790, 1.598169e-4, 2.10646),
        (160, 1.250e-2, 5.293622e-6, 2.09589, 3.832247e-5, 2.06016),
        (320, 6.250e-3, 1.277208e-6, 2.05126, 9.370794e-6, 2.03195),
        (640, 3.125e-3, 3.134886e-7, 2.02651, 2.316119e-6, 2.01646),
    ),
)

TABLE_4_11 = PrintedTable(
    number="4.11",
    caption=(
        "Numerical errors and EOC for the flow along ellipse using the higher order scheme with uniform "
        "velocity α = 1 and nonuniform velocity α(φ) = sin(φ)."
    ),
    setup={
        "scheme": "higher_order",
        "flow": "tangential",
        "curve": "ellipse",
        "a": 2.0,
        "b": 1.0,
        "eps": 0.0,
        "force": 0.0,
        "alpha": {"uniform_velocity": 1.0, "nonuniform_velocity": "sin(2*pi*i/n)"},
        "redistribution": None,
        "omega": None,
        "t_end": 1.0,
        "radius": None,
        "nonuniform_amplitude": None,
        "tol": 1e-8,
        "quantity": "radius",
        "reference": "sqrt(x**2/4 + y**2) = 1",
        "note": (
            "Ellipse (4.14), x_i = 2*cos(2*pi*i/n), y_i = sin(2*pi*i/n); time interval <0, 1> as stated. "
            "Same alpha_i = sin(2*pi*i/n) as Table 4.10, T = 1, error of sqrt(x^2/4 + y^2) against 1 (NOTES "
            "item 13). The columns are the uniform and the nonuniform velocity, not initial distributions."
        ),
    },
    columns=(
        "n",
        "dt",
        "uniform_velocity_radius_error",
        "uniform_velocity_radius_eoc",
        "nonuniform_velocity_radius_error",
        "nonuniform_velocity_radius_eoc",
    ),
    rows=(
        (10, 1.0000e0, 5.958226e-2, None, 5.953970e-2, None),
        (20, 5.0000e-1, 3.010777e-2, 0.98475, 1.384552e-2, 2.10443),
        (40, 2.5000e-1, 1.016811e-2, 1.56608, 3.111526e-3, 2.15373),
        (80, 1.2500e-1, 2.792546e-3, 1.86440, 7.133879e-4, 2.12486),
        (160, 6.2500e-2, 7.041488e-4, 1.98763, 1.683117e-4, 2.08355),
        (320, 3.1250e-2, 1.740029e-4, 2.01677, 4.069448e-5, 2.04823),
        (640, 1.5625e-2, 4.303869e-5, 2.01541, 9.993094e-6, 2.02583),
    ),
)

TABLE_4_12 = PrintedTable(
    number="4.12",
    caption=(
        "Numerical area errors and EOC for the shrinking nonconvex curve using the higher order scheme "
        "without and with tangential redistribution (1.3) with ω = 10."
    ),
    setup={
        "scheme": "higher_order",
        "flow": "curvature",
        "curve": "nonconvex",
        "eps": 1.0,
        "force": 0.0,
        "alpha": {"without_redistribution": 0.0, "with_redistribution": None},
        "redistribution": {"without_redistribution": None, "with_redistribution": "(2.2)"},
        "omega": 10.0,
        "t_end": 0.3,
        "radius": None,
        "nonuniform_amplitude": None,
        "tol": 1e-8,
        "quantity": "area",
        "reference": _DISCRETE_AREA,
        "note": (
            "Nonconvex curve (4.15). T = 0.3 is not stated; a scan of T matches only there (NOTES item 14). "
            "Without redistribution alpha = 0; with it (2.2) with omega = 10 and the sign of NOTES item 2. "
            "The n = 50 'crash' without redistribution happens at t ~ 0.06. Agreement with an independent "
            "implementation is only 3-4 digits (n = 50 with redistribution: ratio 0.981). Reference area A0 "
            "- 2*pi*t with the discrete initial A0 (NOTES item 11). Both n = 50 and n = 100 are printed with "
            "dt = 1.00e-3."
        ),
    },
    columns=(
        "n",
        "dt",
        "without_redistribution_area_error",
        "without_redistribution_area_eoc",
        "with_redistribution_area_error",
        "with_redistribution_area_eoc",
    ),
    rows=(
        (50, 1.00e-3, "crash", None, 1.246709e-2, None),
        (100, 1.00e-3, 8.537182e-3, None, 3.575597e-3, 1.80187),
        (200, 5.00e-4, 2.200680e-3, 1.95581, 9.528804e-4, 1.90782),
        (400, 2.50e-4, 5.548828e-4, 1.98769, 2.431527e-4, 1.97043),
        (800, 1.25e-4, 1.390618e-4, 1.99646, 6.111101e-5, 1.99236),
    ),
)

TABLE_4_13 = PrintedTable(
    number="4.13",
    caption=(
        "Numerical area errors and EOC for the expanding circle using the higher order scheme with uniform "
        "and nonuniform initial distribution of grid points."
    ),
    setup={
        "scheme": "higher_order",
        "flow": "force",
        "curve": "circle",
        "eps": 0.0,
        "force": 1.0,
        "alpha": 0.0,
        "redistribution": None,
        "omega": None,
        "t_end": 0.1,
        "radius": 1.0,
        "nonuniform_amplitude": 0.125,
        "tol": 1e-8,
        "quantity": "area",
        "reference": "pi*(r0 + f*t)**2",
        "note": (
            "f = 1, T = 0.1, r0 = 1 are inferred (exact match; NOTES item 15). Nonuniform amplitude 0.125 "
            "(NOTES item 9); reference pi*(1 + f*t)^2 (NOTES item 11). The scheme is (3.14) with eps = 0 and "
            "alpha = 0, a diagonal system, with the outer normal (NOTES items 1 and 6). The errors are "
            "printed with three-digit exponents (e-003)."
        ),
    },
    columns=(
        "n",
        "dt",
        "uniform_area_error",
        "uniform_area_eoc",
        "nonuniform_area_error",
        "nonuniform_area_eoc",
    ),
    rows=(
        (10, 1.0000e-1, 9.400042e-3, None, 9.179263e-3, None),
        (20, 5.0000e-2, 2.085962e-3, 2.17195, 2.162643e-3, 2.08558),
        (40, 2.5000e-2, 4.539989e-4, 2.19995, 4.938438e-4, 2.13067),
        (80, 1.2500e-2, 1.043818e-4, 2.12082, 1.141157e-4, 2.11356),
        (160, 6.2500e-3, 2.493888e-5, 2.0654, 2.727568e-5, 2.06481),
    ),
)

TABLE_4_14 = PrintedTable(
    number="4.14",
    caption=(
        "Report on CPU times in seconds and numerically computed enclosed area for different choices of time "
        "step Δt when using 3200 grid points in the semi-implicit backward Euler and the higher order "
        "schemes computing evolution of noncovex curve shown in Figure 4.2."
    ),
    setup={
        "scheme": {"semi_implicit": "semi_implicit", "higher_order": "higher_order"},
        "flow": "general",
        "curve": "nonconvex",
        "n": 3200,
        "eps": 1.0,
        "force": 10.0,
        "alpha": None,
        "redistribution": "(2.2)",
        "omega": 1.0,
        "t_end": 0.02,
        "radius": None,
        "nonuniform_amplitude": None,
        "tol": 1e-8,
        "quantity": "area",
        "reference": (
            "gold standard area 3.784484 (semi-implicit dt = 4.882813e-8, higher order dt = 1.25e-5)"
        ),
        "note": (
            "Nonconvex curve (4.15), f = 10, eps = 1, omega = 1, n = 3200, T = 0.02, TOL = 1e-8 (NOTES item "
            "16). The two halves are independent runs. The area is the fourth-order area (4.7); the polygon "
            "area is 8.2e-6 lower. The semi-implicit dt are exact halvings of 3.125e-6 (4.882813e-8 is "
            "printed rounded). The higher-order column reproduces to all 7 digits; the semi-implicit column "
            "converges to the same limit, but its coarse-dt values sit ~1.7e-5 below the paper's "
            "(unresolved). CPU times are the paper's (22.25 s for the higher-order gold run; an independent "
            "NumPy/SciPy code needs 5.0 s). 'noncovex' in the caption is the paper's typo."
        ),
    },
    columns=(
        "semi_implicit_dt",
        "semi_implicit_area",
        "semi_implicit_cpu_s",
        "higher_order_dt",
        "higher_order_area",
        "higher_order_cpu_s",
    ),
    rows=(
        (3.125000e-6, 3.784438, 2.740700e1, 8.00e-4, 3.785275, 9.1300e-1),
        (1.562500e-6, 3.784461, 6.077900e1, 4.00e-4, 3.784689, 1.5980e0),
        (7.812500e-7, 3.784473, 1.293250e2, 2.00e-4, 3.784536, 2.4170e0),
        (3.906250e-7, 3.784478, 2.178270e2, 1.00e-4, 3.784497, 3.3970e0),
        (1.953125e-7, 3.784481, 4.170620e2, 5.00e-5, 3.784487, 8.7530e0),
        (9.765625e-8, 3.784483, 1.027939e3, 2.50e-5, 3.784485, 1.2167e1),
        (4.882813e-8, 3.784484, 2.053100e3, 1.25e-5, 3.784484, 2.2254e1),
    ),
)

TABLES: dict[str, PrintedTable] = {
    "4.1": TABLE_4_1,
    "4.2": TABLE_4_2,
    "4.3": TABLE_4_3,
    "4.4": TABLE_4_4,
    "4.5": TABLE_4_5,
    "4.6": TABLE_4_6,
    "4.7": TABLE_4_7,
    "4.8": TABLE_4_8,
    "4.9": TABLE_4_9,
    "4.10": TABLE_4_10,
    "4.11": TABLE_4_11,
    "4.12": TABLE_4_12,
    "4.13": TABLE_4_13,
    "4.14": TABLE_4_14,
}
