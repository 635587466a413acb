"""Tests of the icvt Python package: the API on the fixtures, the same numbers as the CLI,
bad input raising (never crashing), distances against ../shared/reference and against an
independent exact peer (pygeodesic, Kirsanov's MMP).

Tests that need ../shared or the release `icvt` binary skip with a message when they are
absent (under CI=true a missing ../shared fails instead, as in the Rust suite)."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import icvt

ROOT = Path(__file__).resolve().parents[3]
FIXTURES = ROOT / "fixtures"
SHARED = ROOT.parent / "shared"
ICVT_BIN = Path(os.environ.get("ICVT_BIN", ROOT / "target" / "release" / "icvt"))


def shared(sub: str) -> Path:
    """A path under ../shared, or a skip (a failure under CI=true) when it is absent."""
    p = SHARED / sub
    if not p.exists():
        if os.environ.get("CI") == "true":
            pytest.fail(f"{p} is missing (CI has ../shared beside the clone)")
        pytest.skip(f"{p} is absent: skipping the cross-check that needs it")
    return p


def cli() -> Path:
    """The release icvt binary, or a skip when it was not built."""
    if not ICVT_BIN.exists():
        if os.environ.get("CI") == "true":
            pytest.fail(f"{ICVT_BIN} is missing (.ci/run builds it before pytest)")
        pytest.skip(f"{ICVT_BIN} is absent (cargo build --release -p cvt-cli): skipping")
    return ICVT_BIN


def spring() -> tuple[np.ndarray, np.ndarray]:
    return icvt.read_mesh(FIXTURES / "spring.obj")


# ---------------------------------------------------------------------------------------
# Files and inspection


def test_read_mesh_gives_float64_vertices_and_int64_faces() -> None:
    V, F = spring()
    assert V.dtype == np.float64 and V.ndim == 2 and V.shape[1] == 3
    assert F.dtype == np.int64 and F.ndim == 2 and F.shape[1] == 3
    assert F.min() >= 0 and F.max() < len(V)


@pytest.mark.parametrize("ext", ["obj", "ply", "glb"])
def test_write_then_read_gives_the_same_arrays(tmp_path: Path, ext: str) -> None:
    V, F = icvt.read_mesh(FIXTURES / "torus.obj")
    out = tmp_path / f"t.{ext}"
    icvt.write_mesh(out, V, F)
    V2, F2 = icvt.read_mesh(out)
    if ext == "glb":  # glTF stores float32 positions
        np.testing.assert_allclose(V2, V, rtol=0, atol=1e-6)
    else:
        assert np.array_equal(V2, V)
    assert np.array_equal(F2, F)


def test_inspect_reports_the_fixtures_topology() -> None:
    for name, genus in [("spring.obj", 0), ("torus.obj", 1), ("double_torus.obj", 2), ("genus3.obj", 3)]:
        V, F = icvt.read_mesh(FIXTURES / name)
        info = icvt.inspect(V, F)
        assert info["genus"] == genus, (name, info)
        assert info["manifold"] is True
        assert info["vertices"] == len(V) and info["faces"] == len(F)


def test_inspect_has_the_fields_of_icvt_info_json() -> None:
    exe = cli()
    V, F = spring()
    ours = icvt.inspect(V, F)
    theirs = json.loads(
        subprocess.run([exe, "info", "--json", FIXTURES / "spring.obj"], check=True, capture_output=True, text=True).stdout
    )
    assert set(ours) == set(theirs)
    for key in ["vertices", "faces", "edges", "boundary_loops", "euler_characteristic", "genus", "manifold"]:
        assert ours[key] == theirs[key], key


def test_quality_of_an_equilateral_triangle_is_one() -> None:
    V = np.array([[0, 0, 0], [1, 0, 0], [0.5, math.sqrt(3) / 2, 0]], dtype=np.float64)
    q = icvt.quality(V, np.array([[0, 1, 2]]))
    assert abs(q["q_avg"] - 1) < 1e-12 and abs(q["angle_min_deg"] - 60) < 1e-9


# ---------------------------------------------------------------------------------------
# Bad input: a clear exception, never a crash


def square() -> tuple[np.ndarray, np.ndarray]:
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=np.float64)
    F = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64)
    return V, F


@pytest.mark.parametrize(
    "V, F, error, words",
    [
        (np.zeros((4, 3), dtype=np.int64), square()[1], icvt.ArrayError, "dtype"),
        (np.zeros((4, 2)), square()[1], icvt.ArrayError, "shape"),
        (np.zeros(12), square()[1], icvt.ArrayError, "shape"),
        (square()[0], square()[1].astype(np.float64), icvt.ArrayError, "dtype"),
        (square()[0], np.array([[0, 1, -2]]), icvt.ArrayError, "-2"),
        (square()[0], np.array([[0, 1, 7]]), icvt.IndexOutOfRangeError, "7"),
        (square()[0], np.array([[0, 1, 1]]), icvt.RepeatedIndexError, "face"),
        (square()[0], np.zeros((0, 3), dtype=np.int64), icvt.EmptyMeshError, "no face"),
        (np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0], [0, 1, 0]]), square()[1], icvt.NonFiniteCoordinateError, "vertex 2"),
        (
            np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], dtype=np.float64),
            np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]]),
            icvt.NonManifoldEdgeError,
            "edge",
        ),
        ("not an array", square()[1], icvt.IcvtError, ""),
    ],
)
def test_bad_arrays_raise_a_named_error(V: Any, F: Any, error: type, words: str) -> None:
    with pytest.raises(error) as e:
        icvt.GeodesicSolver(V, F)
    assert words in str(e.value)
    if isinstance(e.value, icvt.MeshError):
        assert e.value.problems and all("kind" in p and "message" in p for p in e.value.problems)


def test_every_entry_point_refuses_a_bad_mesh() -> None:
    V, F = square()
    bad = np.array([[0, 1, 9]])
    calls: list[Callable[[], object]] = [
        lambda: icvt.geodesic_distance(V, bad, [0]),
        lambda: icvt.voronoi(V, bad, n_sites=2),
        lambda: icvt.remesh(V, bad, n_sites=2),
    ]
    for call in calls:
        with pytest.raises(icvt.IndexOutOfRangeError):
            call()
    with pytest.raises(icvt.ArrayError):
        icvt.quality(V, bad)
    with pytest.raises(icvt.ArrayError):
        icvt.write_mesh("never.obj", V, bad)
    assert not Path("never.obj").exists()


def test_bad_files_raise_mesh_file_errors(tmp_path: Path) -> None:
    with pytest.raises(icvt.MeshFileError) as e:
        icvt.read_mesh(tmp_path / "missing.obj")
    assert e.value.kind == "io"
    with pytest.raises(icvt.MeshFileError) as e:
        icvt.read_mesh(FIXTURES / "broken_truncated.ply")
    assert "truncated" in str(e.value).lower() or e.value.kind == "truncated_file"
    with pytest.raises(icvt.MeshFileError) as e:
        icvt.read_mesh(tmp_path / "mesh.xyz")
    assert e.value.kind == "unknown_format"


def test_bad_points_and_parameters_raise() -> None:
    V, F = icvt.read_mesh(FIXTURES / "flat_grid.obj")
    solver = icvt.GeodesicSolver(V, F)
    with pytest.raises(RuntimeError):
        solver.distance_at((np.array([0]), np.array([[1 / 3, 1 / 3, 1 / 3]])))
    with pytest.raises(icvt.PointError):
        solver.distance(vertices=[len(V)])
    with pytest.raises(icvt.PointError):
        solver.distance(points=(np.array([len(F)]), np.array([[1 / 3, 1 / 3, 1 / 3]])))
    with pytest.raises(icvt.PointError):
        solver.distance(points=(np.array([0]), np.array([[0.5, 0.6, -0.1]])))
    with pytest.raises(icvt.ArrayError):
        solver.distance(points=(np.array([0, 1]), np.array([[1 / 3, 1 / 3, 1 / 3]])))
    with pytest.raises(icvt.ArrayError):
        solver.distance()
    with pytest.raises(icvt.ArrayError):
        solver.log_map(0, -1.0)
    cases: list[dict[str, Any]] = [
        dict(n_sites=1),
        dict(n_sites=10, sites=(np.array([0]), np.array([[1.0, 0, 0]]))),
        dict(n_sites=10, method="newton"),
        dict(n_sites=10, density=np.ones(3)),
        dict(n_sites=10, density="flat"),
        dict(n_sites=10, density=-np.ones(len(V))),
        dict(n_sites=10, tol=float("nan")),
        dict(edge_length=-1.0),
        dict(n_sites=10, threads=0),
        dict(),
    ]
    for kwargs in cases:
        with pytest.raises(icvt.ArrayError):
            icvt.remesh(V, F, **kwargs)


def test_a_remesh_estimated_above_the_machines_memory_is_refused_before_any_work() -> None:
    meminfo = Path("/proc/meminfo")
    if not meminfo.exists():
        pytest.skip("the machine's memory is read from Linux's /proc/meminfo")
    total_kb = int(meminfo.read_text().split("MemTotal:")[1].split()[0])
    # 16 kB per site in the estimate: enough sites to pass 90% of the machine.
    n = math.ceil(0.9 * total_kb * 1024 / 16000) + 1000
    V, F = icvt.read_mesh(FIXTURES / "flat_grid.obj")
    with pytest.raises(icvt.IcvtError, match="estimated to need about"):
        icvt.remesh(V, F, n_sites=n)


# ---------------------------------------------------------------------------------------
# Geodesics


def test_distances_on_the_flat_grid_are_euclidean() -> None:
    V, F = icvt.read_mesh(FIXTURES / "flat_grid.obj")
    d = icvt.geodesic_distance(V, F, [0])
    np.testing.assert_allclose(d, np.linalg.norm(V - V[0], axis=1), rtol=1e-12, atol=1e-12)


def test_float32_and_int32_inputs_give_the_float64_answer_of_the_same_values() -> None:
    V, F = icvt.read_mesh(FIXTURES / "torus.obj")
    V32 = V.astype(np.float32)
    a = icvt.geodesic_distance(V32, F.astype(np.int32), np.array([3], dtype=np.int32))
    b = icvt.geodesic_distance(V32.astype(np.float64), F, [3])
    assert np.array_equal(a, b)


def test_solver_queries_agree_with_each_other() -> None:
    V, F = icvt.read_mesh(FIXTURES / "torus.obj")
    solver = icvt.GeodesicSolver(V, F)
    dist, nearest = solver.distance(vertices=[0, 100], points=(np.array([7]), np.array([[0.2, 0.3, 0.5]])))
    assert set(np.unique(nearest)) <= {0, 1, 2} and dist.min() == 0
    # At the vertices' own points the point query gives the vertex distances.
    corners = F[:50, 0]
    faces = np.arange(50)
    bary = np.tile([1.0, 0.0, 0.0], (50, 1))
    d2, n2 = solver.distance_at((faces, bary))
    np.testing.assert_allclose(d2, dist[corners], rtol=1e-12, atol=1e-13)
    assert np.array_equal(n2, nearest[corners])
    # A path's length is the distance between its ends.
    path = solver.path(0, 500)
    length = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    single, _ = solver.distance(vertices=[0])
    assert abs(length - single[500]) <= 1e-9 * single[500]
    np.testing.assert_allclose(path[0], V[0], atol=1e-12)
    np.testing.assert_allclose(path[-1], V[500], atol=1e-12)
    # The log map's norms are the distances.
    ids, coords = solver.log_map(0, float("inf"))
    np.testing.assert_allclose(np.linalg.norm(coords, axis=1), single[ids], rtol=1e-9, atol=1e-12)
    ids_r, _ = solver.log_map(0, 0.5)
    assert set(ids_r) == set(np.nonzero(single <= 0.5)[0])


def reference_meshes() -> list[str]:
    return ["bunny", "kitten", "fertility"]


def reference(name: str) -> tuple[dict[str, Any], icvt.GeodesicSolver, np.ndarray]:
    """The shared reference of `name`, a solver on its mesh, and its target vertices."""
    ref = json.loads(shared(f"reference/geodesic/{name}.json").read_text())
    V, F = icvt.read_mesh(shared(f"meshes/{name}.obj"))
    return ref, icvt.GeodesicSolver(V, F), np.array(ref["targets"])


@pytest.mark.parametrize("name", reference_meshes())
def test_distances_equal_the_shared_reference(name: str) -> None:
    ref, solver, targets = reference(name)
    worst = 0.0
    for case in ref["single_source"]:
        d, _ = solver.distance(vertices=[case["source"]])
        expect = np.array(case["dist"])
        worst = max(worst, float(np.max(np.abs(d[targets] - expect) / np.maximum(expect, 1e-300))))
    assert worst <= 1e-9, worst


@pytest.mark.parametrize("name", reference_meshes())
def test_multi_source_and_point_to_point_distances_equal_the_shared_reference(name: str) -> None:
    ref, solver, targets = reference(name)
    multi = ref["multi_source_nearest"]
    d, _ = solver.distance(vertices=multi["sources"])
    expect = np.array(multi["dist"])
    assert np.max(np.abs(d[targets] - expect) / np.maximum(expect, 1e-300)) <= 1e-9
    checked = 0
    for case in ref["point_to_point"]:
        if not case["independent_codes_agreeing"]:
            continue  # primary-only entries: no second exact code confirms them
        solver.distance(points=(np.array([case["src_face"]]), np.array([case["src_bary"]])))
        at, _ = solver.distance_at((np.array([case["dst_face"]]), np.array([case["dst_bary"]])))
        assert abs(at[0] - case["dist"]) <= 1e-9 * case["dist"], (case["dist"], at[0])
        checked += 1
    assert checked > 0


@pytest.mark.parametrize("name", reference_meshes())
def test_distances_agree_with_pygeodesic(name: str) -> None:
    geodesic = pytest.importorskip("pygeodesic.geodesic")
    V, F = icvt.read_mesh(shared(f"meshes/{name}.obj"))
    peer = geodesic.PyGeodesicAlgorithmExact(V, F.astype(np.int32))
    solver = icvt.GeodesicSolver(V, F)
    rng = np.random.default_rng(7)
    for source in rng.choice(len(V), size=3, replace=False):
        ours, _ = solver.distance(vertices=[int(source)])
        theirs, _ = peer.geodesicDistances(np.array([source], dtype=np.int32), None)
        both = np.isfinite(ours) & np.isfinite(theirs) & (theirs < 1e99)
        assert both.mean() >= 0.99, (source, both.mean())
        rel = np.abs(ours[both] - theirs[both]) / np.maximum(theirs[both], 1e-12)
        rel[theirs[both] == 0] = np.abs(ours[both][theirs[both] == 0])
        assert rel.max() <= 1e-7, (source, rel.max())


# ---------------------------------------------------------------------------------------
# Voronoi and remesh


def test_voronoi_cells_cover_the_mesh() -> None:
    V, F = icvt.read_mesh(FIXTURES / "icosphere.obj")
    cell, areas, (DV, DF), problems = icvt.voronoi(V, F, n_sites=40, seed=3)
    assert cell.shape == (len(V),) and cell.min() >= 0 and cell.max() < 40
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    total = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    assert abs(areas.sum() - total) <= 1e-12 * total
    assert DV.shape == (40, 3) and len(DF) == 2 * 40 - 4 and problems == []


def test_voronoi_of_given_sites_keeps_them() -> None:
    V, F = icvt.read_mesh(FIXTURES / "flat_grid.obj")
    faces = np.array([0, len(F) - 1])
    bary = np.array([[0.2, 0.3, 0.5], [0.6, 0.2, 0.2]])
    cell, areas, (DV, DF), _ = icvt.voronoi(V, F, sites=(faces, bary))
    expect = (bary[:, :, None] * V[F[faces]]).sum(axis=1)
    np.testing.assert_allclose(DV, expect, atol=1e-12)
    assert set(np.unique(cell)) == {0, 1}


def test_remesh_gives_the_same_numbers_as_the_cli(tmp_path: Path) -> None:
    exe = cli()
    out, report, sites = tmp_path / "o.obj", tmp_path / "r.json", tmp_path / "s.csv"
    done = subprocess.run(
        [exe, "remesh", FIXTURES / "spring.obj", "--sites", "300", "--max-iter", "12", "--out", out,
         "--report", report, "--sites-out", sites, "--quiet"],
        check=False,
    )
    # 0: a valid dual, 3: written with problems (a short run); both write every output.
    assert done.returncode in (0, 3)
    V, F = spring()
    V2, F2, r = icvt.remesh(V, F, n_sites=300, max_iter=12)
    CV, CF = icvt.read_mesh(out)
    assert np.array_equal(V2, CV) and np.array_equal(F2, CF)
    rows = np.loadtxt(sites, delimiter=",", skiprows=1)
    assert np.array_equal(r["sites_face"], rows[:, 0].astype(np.int64))
    assert np.array_equal(r["sites_bary"], rows[:, 1:])
    theirs = json.loads(report.read_text())
    assert list(r["energy"]) == theirs["energy"]
    assert r["stop_reason"] == theirs["stop_reason"]
    assert r["quality"]["q_avg"] == theirs["quality"]["q_avg"]


def test_an_open_surface_keeps_its_boundary_as_the_cli_does(tmp_path: Path) -> None:
    exe = cli()
    out, report = tmp_path / "o.obj", tmp_path / "r.json"
    annulus = FIXTURES / "annulus.obj"
    done = subprocess.run(
        [exe, "remesh", annulus, "--sites", "200", "--max-iter", "10", "--out", out,
         "--report", report, "--quiet"],
        check=False,
    )
    assert done.returncode in (0, 3)
    V, F = icvt.read_mesh(annulus)
    V2, F2, r = icvt.remesh(V, F, n_sites=200, max_iter=10)
    CV, CF = icvt.read_mesh(out)
    assert np.array_equal(V2, CV) and np.array_equal(F2, CF)
    assert r["boundary"] == json.loads(report.read_text())["boundary"]
    assert r["boundary"]["loops"] == 2 and r["boundary"]["sites"] > 0
    # The area kept (a free run loses about a tenth of it here).
    area = icvt.inspect(V, F)["area"]
    assert abs(icvt.inspect(V2, F2)["area"] - area) < 0.01 * area
    _, _, free = icvt.remesh(V, F, n_sites=200, max_iter=10, boundary="free")
    assert free["boundary"] is None
    with pytest.raises(icvt.ArrayError):
        icvt.remesh(V, F, n_sites=200, boundary="clip")  # type: ignore[arg-type]
    with pytest.warns(UserWarning, match="too few to keep the boundary loops"):
        icvt.remesh(V, F, n_sites=6, max_iter=2)


def test_creases_are_kept_as_the_cli_keeps_them(tmp_path: Path) -> None:
    exe = cli()
    out, report = tmp_path / "o.obj", tmp_path / "r.json"
    box = FIXTURES / "box_jittered.obj"
    done = subprocess.run(
        [exe, "remesh", box, "--sites", "200", "--max-iter", "10", "--creases", "60",
         "--out", out, "--report", report, "--quiet"],
        check=False,
    )
    assert done.returncode in (0, 3)
    V, F = icvt.read_mesh(box)
    V2, F2, r = icvt.remesh(V, F, n_sites=200, max_iter=10, creases=60)
    CV, CF = icvt.read_mesh(out)
    assert np.array_equal(V2, CV) and np.array_equal(F2, CF)
    theirs = json.loads(report.read_text())
    assert r["creases"] == theirs["creases"]
    assert r["boundary"] is None and theirs["boundary"] is None
    # The box's 12 edges, its 8 corners fixed.
    assert r["creases"]["corners"] == 8 and r["creases"]["curves"] == 12
    _, _, off = icvt.remesh(V, F, n_sites=200, max_iter=2)
    assert off["creases"] is None
    for bad in (0.0, 180.0, float("nan")):
        with pytest.raises(icvt.ArrayError, match="creases"):
            icvt.remesh(V, F, n_sites=200, creases=bad)


def test_remesh_report_and_threads() -> None:
    V, F = icvt.read_mesh(FIXTURES / "icosphere.obj")
    V1, F1, r1 = icvt.remesh(V, F, n_sites=200, max_iter=20, threads=1)
    V2, F2, r2 = icvt.remesh(V, F, n_sites=200, max_iter=20, threads=2)
    assert np.array_equal(V1, V2) and np.array_equal(F1, F2)
    assert list(r1["energy"]) == list(r2["energy"])
    assert r1["dual"]["genus"] == 0 and r1["dual"]["manifold"] and r1["dual"]["problems"] == []
    assert len(r1["energy"]) == r1["iterations"] + 1 == len(r1["time_s"]["diagram"])
    assert r1["sites_position"].shape == (200, 3) and len(V1) == 200
    q = icvt.quality(V1, F1)
    assert q == r1["quality"]


def test_remesh_by_edge_length_and_with_curvature_density() -> None:
    V, F = icvt.read_mesh(FIXTURES / "torus.obj")
    info = icvt.inspect(V, F)
    area = info["area"] if "area" in info else None
    V2, F2, r = icvt.remesh(V, F, edge_length=0.3, max_iter=5)
    if area is not None:
        assert len(V2) == round(2 * area / (math.sqrt(3) * 0.09))
    V3, F3, r3 = icvt.remesh(V, F, n_sites=100, max_iter=5, density="curvature")
    assert len(V3) == 100 and r3["dual"]["genus"] == 1


@pytest.mark.parametrize("threads", [None, 1])
def test_ctrl_c_interrupts_a_long_remesh(threads: int | None) -> None:
    code = (
        "import icvt\n"
        f"V, F = icvt.read_mesh({str(FIXTURES / 'spring.obj')!r})\n"
        "print('started', flush=True)\n"
        f"icvt.remesh(V, F, n_sites=3000, max_iter=200, threads={threads})\n"
        "print('finished', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout is not None
    assert p.stdout.readline().strip() == "started"
    time.sleep(2.0)
    p.send_signal(signal.SIGINT)
    t = time.time()
    out, err = p.communicate(timeout=60)
    assert p.returncode != 0 and "KeyboardInterrupt" in err, (p.returncode, err)
    assert "finished" not in out
    assert time.time() - t < 30


def test_big_endian_arrays_and_empty_source_lists_are_accepted() -> None:
    V, F = icvt.read_mesh(FIXTURES / "torus.obj")
    a = icvt.geodesic_distance(V.astype(">f8"), F.astype(">i4"), np.array([3], dtype=">i8"))
    b = icvt.geodesic_distance(V, F, [3])
    assert np.array_equal(a, b)
    solver = icvt.GeodesicSolver(V, F)
    d1, _ = solver.distance(vertices=[], points=(np.array([7]), np.array([[0.2, 0.3, 0.5]])))
    d2, _ = solver.distance(points=(np.array([7]), np.array([[0.2, 0.3, 0.5]])))
    assert np.array_equal(d1, d2)


def test_coordinates_near_the_largest_double_give_the_unit_scale_diagram() -> None:
    V, F = icvt.read_mesh(FIXTURES / "icosphere.obj")
    # A power-of-two scale is exact: the same cells and the same dual (areas, in squared
    # file units, are past the double range there).
    cell, _, (_, DF), _ = icvt.voronoi(V, F, n_sites=20, seed=1)
    cell_big, _, (_, DF_big), _ = icvt.voronoi(V * 2.0**1020, F, n_sites=20, seed=1)
    assert np.array_equal(cell, cell_big) and np.array_equal(DF, DF_big)
    d = icvt.geodesic_distance(V, F, [0])
    d_big = icvt.geodesic_distance(V * 2.0**1020, F, [0])
    assert np.array_equal(d_big, d * 2.0**1020)


def test_report_fields_and_density_forms_follow_the_cli() -> None:
    V, F = icvt.read_mesh(FIXTURES / "torus.obj")
    _, _, r = icvt.remesh(V, F, n_sites=60, max_iter=3, density="curvature:2")
    assert r["method"] == "lbfgs" and r["duplicates_merged"] == []
    with pytest.raises(icvt.ArrayError):
        icvt.remesh(V, F, n_sites=60, density=np.zeros(len(V)))
    with pytest.raises(icvt.ArrayError):
        icvt.remesh(V, F, n_sites=60, density="curvature:x")
    cell, areas, _, _ = icvt.voronoi(V, F, n_sites=1)
    assert set(np.unique(cell)) == {0} and len(areas) == 1
