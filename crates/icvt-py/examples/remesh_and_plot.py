"""Loads a mesh, remeshes it with icvt and plots the quality histogram of the result.

    python crates/icvt-py/examples/remesh_and_plot.py [MESH] [N_SITES] [OUT.png]

Defaults: the bundled spring fixture, 600 sites, quality.png. Needs matplotlib (only this
example does).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import numpy.typing as npt

import icvt


def triangle_quality(V: npt.NDArray[np.float64], F: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
    """Q = 2·sqrt(3)·S / (p·h) per triangle, p the half-perimeter and h the longest edge
    (1 for an equilateral triangle), as icvt.quality averages it."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    e = np.stack([np.linalg.norm(b - a, axis=1), np.linalg.norm(c - b, axis=1), np.linalg.norm(a - c, axis=1)])
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    p = 0.5 * e.sum(axis=0)
    q: npt.NDArray[np.float64] = 2.0 * np.sqrt(3.0) * area / (p * e.max(axis=0))
    return q


def main() -> None:
    root = Path(__file__).resolve().parents[3]
    mesh = sys.argv[1] if len(sys.argv) > 1 else str(root / "fixtures" / "spring.obj")
    n_sites = int(sys.argv[2]) if len(sys.argv) > 2 else 600
    out = sys.argv[3] if len(sys.argv) > 3 else "quality.png"

    V, F = icvt.read_mesh(mesh)
    V2, F2, report = icvt.remesh(V, F, n_sites=n_sites, progress=True)
    summary = report["quality"]
    print(
        f"{len(V2)} vertices, {len(F2)} triangles; {report['iterations']} iterations "
        f"({report['stop_reason']}); Q_avg {summary['q_avg']:.3f}, "
        f"smallest angle {summary['angle_min_deg']:.1f} deg"
    )
    q = triangle_quality(V2, F2)
    assert abs(float(q.mean()) - summary["q_avg"]) < 1e-9

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.hist(q, bins=40, range=(0.4, 1.0), color="#4a7bb7")
    ax.set_xlabel("triangle quality Q (1: equilateral)")
    ax.set_ylabel("triangles")
    ax.set_title(f"{Path(mesh).name}, {len(V2)} sites: Q_avg {summary['q_avg']:.3f}")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
