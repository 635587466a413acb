"""Times the same remesh from Python and from the CLI, alternating, and prints the minimum
of each (file reading, validation and writing not counted: the optimisation's wall time,
which both report: the CLI report's `time_s.optimise`, the package's `run_s`).

    python crates/icvt-py/examples/time_against_cli.py MESH SITES ITERATIONS [ROUNDS] [ICVT]

ICVT is the release binary (default: target/release/icvt of this checkout).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import icvt


def main() -> None:
    mesh, sites, iters = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    rounds = int(sys.argv[4]) if len(sys.argv) > 4 else 3
    root = Path(__file__).resolve().parents[3]
    exe = sys.argv[5] if len(sys.argv) > 5 else str(root / "target" / "release" / "icvt")
    V, F = icvt.read_mesh(mesh)
    cli_s: list[float] = []
    py_s: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(rounds):
            report = Path(tmp) / "r.json"
            subprocess.run(
                [exe, "remesh", mesh, "--sites", str(sites), "--max-iter", str(iters), "--out",
                 str(Path(tmp) / "o.obj"), "--report", str(report), "--quiet"],
                check=False,
            )
            cli = json.loads(report.read_text())
            cli_s.append(cli["time_s"]["optimise"])
            _, _, r = icvt.remesh(V, F, n_sites=sites, max_iter=iters)
            py_s.append(r["run_s"])
            assert list(r["energy"]) == cli["energy"], "not the same run"
            print(f"round {k + 1}: cli {cli_s[-1]:.3f} s, python {py_s[-1]:.3f} s", flush=True)
    a, b = min(cli_s), min(py_s)
    print(f"minimum of {rounds}: cli {a:.3f} s, python {b:.3f} s, python / cli {b / a:.3f}")


if __name__ == "__main__":
    main()
