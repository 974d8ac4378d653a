"""The nonconvex curve (4.15) of Balažovjech & Mikula shrinking by curvature, without and with
tangential redistribution (their Table 4.12 and Figure 4.1), drawn side by side.

Run it headless with ``MPLBACKEND=Agg python examples/shrinking_nonconvex.py [OUTPUT_DIR]``
(default ``curveflow-out``); it writes ``shrinking-nonconvex.png`` and prints the area lost
against the exact 2πt.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import curveflow as cf


def main(out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    curve = cf.shapes.nonconvex(100)
    flow = cf.CurvatureFlow(eps=1.0)
    runs = {
        "without redistribution": None,
        "with redistribution, ω = 10": cf.Redistribution(omega=10.0),
    }
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.5), layout="constrained", sharex=True, sharey=True)
    for ax, (label, redistribution) in zip(axes, runs.items(), strict=True):
        sol = cf.evolve(
            curve, flow, redistribution=redistribution, dt=1e-3, t_end=0.25, save_every=50, max_iter=10_000
        )
        sol.plot(ax=ax, snapshots=6)
        ax.set_title(f"{label}\nspacing ratio at t = {sol.times[-1]:g}: {sol.spacing_ratio[-1]:.2g}")
        lost = sol.area[0] - sol.area[-1]
        print(f"{label}: area lost {lost:.6f}, exact 2πt = {2 * np.pi * sol.times[-1]:.6f}")
    path = out / "shrinking-nonconvex.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"wrote {path}")
    return path


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "curveflow-out"))
