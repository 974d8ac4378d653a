"""Tables 5.1-5.4 of Mikula & Ševčovič (2005), transcribed as printed.

Source: K. Mikula, D. Ševčovič, "Tangentially stabilized Lagrangian algorithm for elastic curve evolution
driven by intrinsic Laplacian of curvature". The header of the text names no venue; reference [18] of
Balažovjech & Mikula (2011) cites it as: Proceedings of ALGORITMY 2005 - Conference on Scientific Computing,
Podbanské, Slovakia, 2005, Publishing House of STU, Bratislava, 2005, pp. 32-41.

Every number of every table is given exactly as typeset (the time 0 is written ``0.0``). Nothing is rounded or
corrected here: known misprints and the inferred run parameters are described in each table's
``setup["note"]`` (after ``shared/papers/NOTES.md``, second part).

Keys of ``setup``:

- ``scheme``: ``"semi_implicit_flowing_finite_volume"`` (section 4 of the paper); ``flow``:
  ``"intrinsic_laplacian_of_curvature"`` (beta = -k_ss, (1.1)).
- ``curve``, ``a``, ``b``: the ellipse x = a*cos(z), y = b*sin(z), nodes at z = 2*pi*i/n.
- ``n``, ``tau``: the number of nodes and the time step (Table 5.4 has them in its rows); ``t_end``: the final
  time.
- ``redistribution``: the weights ``{"eps1", "kappa1", "kappa2", "eps2"}`` of (4.1), omega = kappa1 +
  kappa2*B; in Table 5.4 a dict of three weight sets keyed by the column-name prefix (``none``, ``au``,
  ``ld``). ``redistribution_name``: ``"none"``, ``"AU"`` or ``"LD"``.
- ``solver``, ``solver_tol``: the paper's Gauss-Seidel iterations, stopped when the maximum-norm difference of
  subsequent iterates is below TOL.
- ``quantity``: what the value columns are; ``note``: what NOTES.md says about the table.
"""

from __future__ import annotations

from curveflow.papers.balazovjech_mikula_2011_data import PrintedTable

_NONE = {"eps1": 0.0, "kappa1": 0.0, "kappa2": 0.0, "eps2": 0.0}
_AU_5_2 = {"eps1": 1.0, "kappa1": 2.0, "kappa2": 0.0, "eps2": 0.0}
_AU_5_4 = {"eps1": 1.0, "kappa1": 1.0, "kappa2": 0.0, "eps2": 0.0}
_LD = {"eps1": 0.0, "kappa1": 0.0, "kappa2": 0.0, "eps2": 1.0}

_ELLIPSE_COLUMNS = ("time", "length", "area", "isoperimetric_ratio", "min_r_over_max_r")
_ELLIPSE_QUANTITY = (
    "polygon length sum|x_i - x_{i-1}|, polygon area, L^2/(4*pi*A) truncated to 4 decimals, min r_i / max "
    "r_i with r = exp(eta)"
)
_ELLIPSE_NOTE = (
    "Ellipse x = 2*cos(z), y = sin(z), nodes at z = 2*pi*i/n, n = 100, tau = 1e-3 (NOTES item 8). r comes "
    "from eta and is never reset from the polygon edges (NOTES item 2). Length and area are those of the "
    "polygon, min r/max r uses r = exp(eta), and the printed isoperimetric ratio is truncated, not rounded, "
    "to 4 decimals (NOTES item 7). An independent implementation agrees to |dL| <= 1e-3 and |dA| <= 1.5e-3 "
    "at every printed time (5 digits at t = 0.2, 3-4 at t = 2) and min r/max r within 0.01. Gauss-Seidel "
    "with TOL = 1e-10 is not converged; its bias (1e-5 to 1e-4 in x by t = 2) is the size of the remaining "
    "differences (NOTES item 9)."
)

TABLE_5_1 = PrintedTable(
    number="5.1",
    caption=(
        "Values of several quantities in evolution of initial ellipse computed without tangential "
        "redistribution."
    ),
    setup={
        "scheme": "semi_implicit_flowing_finite_volume",
        "flow": "intrinsic_laplacian_of_curvature",
        "curve": "ellipse",
        "a": 2.0,
        "b": 1.0,
        "n": 100,
        "tau": 1e-3,
        "t_end": 2.0,
        "redistribution_name": "none",
        "redistribution": _NONE,
        "solver": "gauss_seidel",
        "solver_tol": 1e-10,
        "quantity": _ELLIPSE_QUANTITY,
        "note": (
            "No redistribution: eps1 = omega = eps2 = 0. "
            + _ELLIPSE_NOTE
            + " Exception: at t = 0.2 the paper prints min r/max r = 0.36 but every variant gives 0.324 "
            "(likely a misprint)."
        ),
    },
    columns=_ELLIPSE_COLUMNS,
    rows=(
        (0.0, 9.686855, 6.279052, 1.1892, 0.50),
        (0.2, 9.163085, 6.275085, 1.0647, 0.36),
        (0.4, 8.972153, 6.272706, 1.0212, 0.27),
        (0.6, 8.907421, 6.270957, 1.0068, 0.24),
        (0.8, 8.886850, 6.269648, 1.0024, 0.23),
        (1.0, 8.880245, 6.268606, 1.0010, 0.22),
        (2.0, 8.875194, 6.264775, 1.0005, 0.21),
    ),
)

TABLE_5_2 = PrintedTable(
    number="5.2",
    caption=(
        "Several quantities in evolution of initial ellipse computed with AU redistribution (ε1 = 1, κ1 = 2, "
        "κ2 = 0, ε2 = 0)."
    ),
    setup={
        "scheme": "semi_implicit_flowing_finite_volume",
        "flow": "intrinsic_laplacian_of_curvature",
        "curve": "ellipse",
        "a": 2.0,
        "b": 1.0,
        "n": 100,
        "tau": 1e-3,
        "t_end": 2.0,
        "redistribution_name": "AU",
        "redistribution": _AU_5_2,
        "solver": "gauss_seidel",
        "solver_tol": 1e-10,
        "quantity": _ELLIPSE_QUANTITY,
        "note": (
            "AU redistribution eps1 = 1, kappa1 = 2, kappa2 = 0, eps2 = 0 as in the caption. "
            + _ELLIPSE_NOTE
            + " The area at t = 2 exceeding 2*pi comes from a defect of the scheme: a regular polygon is not "
            "a discrete steady state and its area grows at an O(h^2) rate (NOTES item 12)."
        ),
    },
    columns=_ELLIPSE_COLUMNS,
    rows=(
        (0.0, 9.686855, 6.279052, 1.1892, 0.50),
        (0.2, 9.164443, 6.278972, 1.0644, 0.63),
        (0.4, 8.974767, 6.279188, 1.0207, 0.74),
        (0.6, 8.911797, 6.279617, 1.0064, 0.82),
        (0.8, 8.892818, 6.280140, 1.0020, 0.87),
        (1.0, 8.887552, 6.280698, 1.0008, 0.92),
        (2.0, 8.887520, 6.283582, 1.0003, 0.99),
    ),
)

TABLE_5_3 = PrintedTable(
    number="5.3",
    caption=(
        "Values of several quantities in evolution of initial ellipse computed with LD redistribution (ε1 = "
        "0, ω = 0, ε2 = 1)."
    ),
    setup={
        "scheme": "semi_implicit_flowing_finite_volume",
        "flow": "intrinsic_laplacian_of_curvature",
        "curve": "ellipse",
        "a": 2.0,
        "b": 1.0,
        "n": 100,
        "tau": 1e-3,
        "t_end": 2.0,
        "redistribution_name": "LD",
        "redistribution": _LD,
        "solver": "gauss_seidel",
        "solver_tol": 1e-10,
        "quantity": _ELLIPSE_QUANTITY,
        "note": (
            "LD redistribution eps1 = 0, kappa1 = kappa2 = 0 (omega = 0), eps2 = 1; the eta update is then a "
            "cyclic tridiagonal system. " + _ELLIPSE_NOTE
        ),
    },
    columns=_ELLIPSE_COLUMNS,
    rows=(
        (0.0, 9.686855, 6.279052, 1.1892, 0.50),
        (0.2, 9.163794, 6.276898, 1.0646, 0.51),
        (0.4, 8.973502, 6.275995, 1.0210, 0.54),
        (0.6, 8.909531, 6.275432, 1.0065, 0.60),
        (0.8, 8.889626, 6.275057, 1.0021, 0.68),
        (1.0, 8.883579, 6.274777, 1.0008, 0.75),
        (2.0, 8.880521, 6.273700, 1.0003, 0.95),
    ),
)

TABLE_5_4 = PrintedTable(
    number="5.4",
    caption=(
        "Maximal errors in area enclosed by evolving curve starting with initial ellipse in time interval "
        "[0, 0.96]."
    ),
    setup={
        "scheme": "semi_implicit_flowing_finite_volume",
        "flow": "intrinsic_laplacian_of_curvature",
        "curve": "ellipse",
        "a": 2.0,
        "b": 1.0,
        "t_end": 0.96,
        "redistribution_name": {"none": "none", "au": "AU", "ld": "LD"},
        "redistribution": {"none": _NONE, "au": _AU_5_4, "ld": _LD},
        "solver": "gauss_seidel",
        "solver_tol": 1e-10,
        "quantity": "max over t in [0, 0.96] of |A(t) - A(0)|, A(0) the area of the initial polygon",
        "note": (
            "'Area error' is max over t in [0, 0.96] of |A(t) - A(0)| with A(0) the area of the initial "
            "polygon, not 2*pi (the n = 10 polygon alone is 0.405 short). AU: eps1 = 1, kappa1 = 1, kappa2 = "
            "0, eps2 = 0 as stated in the text (NOTES item 10). tau = 6.4/n^2 (tau ~ h^2). Agreement of an "
            "independent implementation is in magnitude and trend (within ~5-20% for n >= 40; the coarse "
            "rows are very sensitive to the initial curvature formula); errors fall roughly like h^2 and AU "
            "is > 10x better than none for n >= 20. The last-refinement EOC 2.41 implied by the "
            "no-redistribution column (not printed) comes from the Gauss-Seidel bias (direct solve: 2.01; "
            "NOTES item 9)."
        ),
    },
    columns=("n", "tau", "none_area_error", "au_area_error", "ld_area_error"),
    rows=(
        (10, 0.064, 0.352329, 0.095360, 0.088189),
        (20, 0.016, 0.141946, 0.012779, 0.042644),
        (40, 0.004, 0.045651, 0.002907, 0.016452),
        (80, 0.001, 0.012214, 0.000916, 0.004930),
        (160, 0.00025, 0.002296, 0.000197, 0.001067),
    ),
)

TABLES: dict[str, PrintedTable] = {
    "5.1": TABLE_5_1,
    "5.2": TABLE_5_2,
    "5.3": TABLE_5_3,
    "5.4": TABLE_5_4,
}
