//! Python bindings of icvt: exact geodesic distances (ICH with kept windows), geodesic
//! Voronoi diagrams and intrinsic CVT remeshing on `(V, F)` NumPy arrays.
//!
//! Everything here converts arrays, calls the library crates (`halfedge`, `ich`, `expmap`,
//! `gvd`, `cvt-opt`) with the settings `icvt` uses, and converts back; no computation of
//! its own. The GIL is released while the library computes; a remesh checks for Ctrl-C
//! after every iteration and stops with `KeyboardInterrupt`.

// The mesh arrays are `V` and `F` in Python, as in libigl and potpourri3d.
#![allow(non_snake_case)]

use cvt_opt::{Method, Options, Remesher};
use halfedge::{FaceId, Inspection, IntrinsicGeometry, Mesh, SurfacePoint, TriangleSoup, VertexId};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods, ndarray::Array2,
};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

create_exception!(
    icvt,
    IcvtError,
    PyValueError,
    "Base class of the errors icvt raises for bad input."
);
create_exception!(
    icvt,
    ArrayError,
    IcvtError,
    "An input array of the wrong dtype, shape or values."
);
create_exception!(
    icvt,
    MeshFileError,
    IcvtError,
    "A mesh file that cannot be read (missing, unknown format, malformed, truncated); `kind` names the problem."
);
create_exception!(
    icvt,
    PointError,
    IcvtError,
    "A surface point (vertex id, or face and barycentric coordinates) that is not on the mesh."
);
create_exception!(
    icvt,
    MeshError,
    IcvtError,
    "The mesh is not a valid manifold triangle mesh; `problems` lists every problem found (dicts with kind, severity, count, first, message)."
);
create_exception!(icvt, EmptyMeshError, MeshError, "The mesh has no face.");
create_exception!(
    icvt,
    IndexOutOfRangeError,
    MeshError,
    "A face uses a vertex index past the vertex count."
);
create_exception!(
    icvt,
    RepeatedIndexError,
    MeshError,
    "A face uses one vertex twice."
);
create_exception!(
    icvt,
    DuplicateFaceError,
    MeshError,
    "Two faces use the same three vertices."
);
create_exception!(
    icvt,
    NonManifoldEdgeError,
    MeshError,
    "An edge has more than two faces."
);
create_exception!(
    icvt,
    NonManifoldVertexError,
    MeshError,
    "The faces around a vertex form more than one fan."
);
create_exception!(
    icvt,
    InconsistentOrientationError,
    MeshError,
    "Two faces sharing an edge run it in the same direction."
);
create_exception!(
    icvt,
    NonFiniteCoordinateError,
    MeshError,
    "A vertex used by a face has a NaN or infinite coordinate."
);
create_exception!(icvt, ZeroAreaFaceError, MeshError, "A face has zero area.");
create_exception!(
    icvt,
    ComputationError,
    PyRuntimeError,
    "A computation that failed on valid input (please report it)."
);

/// Runs `f` with the GIL released; a panic inside (a bug) becomes a `ComputationError`
/// instead of a `PanicException`.
fn released<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)))
        .map_err(|p| {
            let what = p
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| p.downcast_ref::<&str>().copied())
                .unwrap_or("a panic");
            ComputationError::new_err(format!("internal error: {what} (please report it)"))
        })
}

/// The error of a library computation on valid input.
fn computation<E: std::fmt::Display>(e: E) -> PyErr {
    ComputationError::new_err(e.to_string())
}

// ---------------------------------------------------------------------------------------
// Arrays in

/// `obj` as a NumPy array (lists and other array-likes are converted as `numpy.asarray`
/// does).
fn as_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyUntypedArray>> {
    obj.py()
        .import("numpy")?
        .getattr("asarray")?
        .call1((obj,))?
        .cast_into::<PyUntypedArray>()
        .map_err(|_| ArrayError::new_err(format!("{name}: not convertible to an array")))
}

/// `obj` as a NumPy array ([`as_array`]), checked to be 2-D with `cols` columns.
fn array2<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    cols: usize,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let arr = as_array(obj, name)?;
    let shape = arr.shape();
    if shape.len() != 2 || shape[1] != cols {
        return Err(ArrayError::new_err(format!(
            "{name}: expected shape (n, {cols}), got {shape:?}"
        )));
    }
    Ok(arr)
}

/// A dtype's kind letter (`f`, `i`, `u`, ...) and size in bytes.
fn dtype_of(arr: &Bound<'_, PyUntypedArray>) -> (u8, usize) {
    let d = arr.dtype();
    (d.kind(), d.itemsize())
}

/// The dtype's name, for messages.
fn dtype_name(arr: &Bound<'_, PyUntypedArray>) -> String {
    arr.dtype()
        .str()
        .map_or_else(|_| "?".to_string(), |s| s.to_string())
}

/// Rows of a float32 or float64 `(n, C)` array as f64.
fn float_rows<const C: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; C]>> {
    array2(obj, name, C)?;
    let (values, _) = flat_values::<f64, f64, f32>(obj, name, b'f', "float32 or float64")?;
    Ok(values
        .chunks_exact(C)
        .map(|r| std::array::from_fn(|k| r[k]))
        .collect())
}

/// An array of any shape of one of two dtypes (`kind` letter, 8- and 4-byte sizes),
/// flattened and widened to `W`, with its shape; `expected` names the dtypes for the
/// message.
fn flat_values<W, A, B>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    kind: u8,
    expected: &str,
) -> PyResult<(Vec<W>, Vec<usize>)>
where
    A: numpy::Element + Copy + Into<W>,
    B: numpy::Element + Copy + Into<W>,
{
    let arr = as_array(obj, name)?;
    let shape = arr.shape().to_vec();
    if arr.len() == 0 {
        // An empty list has numpy's default dtype (float64): nothing to convert.
        return Ok((Vec::new(), shape));
    }
    // The values in the machine's byte order (a big-endian array is converted).
    let np = obj.py().import("numpy")?;
    let native = arr.dtype().call_method1("newbyteorder", ("=",))?;
    let flat = np
        .getattr("ravel")?
        .call1((np.getattr("asarray")?.call1((&arr, native))?,))?
        .cast_into::<PyUntypedArray>()?;
    let values = match dtype_of(&arr) {
        (k, 8) if k == kind => widen::<A, W>(&flat)?,
        (k, 4) if k == kind => widen::<B, W>(&flat)?,
        _ => {
            return Err(ArrayError::new_err(format!(
                "{name}: dtype {} (expected {expected})",
                dtype_name(&arr)
            )));
        }
    };
    Ok((values, shape))
}

/// The values of a 1-D array of element type `T`, widened to `W`.
fn widen<T: numpy::Element + Copy + Into<W>, W>(
    flat: &Bound<'_, PyUntypedArray>,
) -> PyResult<Vec<W>> {
    Ok(flat
        .cast::<PyArray1<T>>()?
        .readonly()
        .as_array()
        .iter()
        .map(|&x| x.into())
        .collect())
}

/// An int32 or int64 array of any shape, flattened, as i64, with its shape.
fn int_values(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<i64>, Vec<usize>)> {
    flat_values::<i64, i64, i32>(obj, name, b'i', "int32 or int64")
}

/// Face rows of an int32 or int64 `(m, 3)` array, as vertex indices.
fn face_rows(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[u32; 3]>> {
    array2(obj, name, 3)?;
    let (values, _) = int_values(obj, name)?;
    values
        .chunks_exact(3)
        .enumerate()
        .map(|(row, c)| {
            let mut t = [0u32; 3];
            for k in 0..3 {
                t[k] = u32::try_from(c[k]).map_err(|_| {
                    ArrayError::new_err(format!(
                        "{name}: row {row} has index {} (indices are 0 to 2^32-1)",
                        c[k]
                    ))
                })?;
            }
            Ok(t)
        })
        .collect()
}

/// Checks that every face uses vertices below `n` (the rows of `V`).
fn faces_within(faces: &[[u32; 3]], n: usize) -> PyResult<()> {
    match faces
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&i| i as usize >= n))
    {
        Some((row, t)) => Err(ArrayError::new_err(format!(
            "F: row {row} {t:?} uses a vertex past the {n} of V"
        ))),
        None => Ok(()),
    }
}

/// A valid mesh built from arrays, in the unit icvt computes in.
struct Prepared {
    soup: TriangleSoup,
    mesh: Mesh,
    geometry: IntrinsicGeometry,
    /// Lengths computed on `geometry` times this are in the arrays' units
    /// ([`Inspection::working_unit`]).
    unit: f64,
}

impl Prepared {
    /// The vertex positions in the arrays' units.
    fn positions(&self) -> Vec<glam::DVec3> {
        self.soup.positions()
    }
}

/// The problems of an inspection as Python dicts.
fn problem_list<'py>(py: Python<'py>, inspection: &Inspection) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for p in &inspection.problems {
        let d = PyDict::new(py);
        d.set_item("kind", p.kind.name())?;
        d.set_item(
            "severity",
            if p.kind.is_error() {
                "error"
            } else {
                "warning"
            },
        )?;
        d.set_item("count", p.count)?;
        d.set_item("first", p.first)?;
        d.set_item("message", &p.message)?;
        list.append(d)?;
    }
    Ok(list)
}

/// The exception for an invalid mesh: the class of its first error-level problem, with
/// every problem in `problems`.
fn mesh_error(py: Python<'_>, inspection: &Inspection) -> PyErr {
    use halfedge::ProblemKind as K;
    let errors: Vec<_> = inspection
        .problems
        .iter()
        .filter(|p| p.kind.is_error())
        .collect();
    let message = format!(
        "not a valid manifold triangle mesh: {}",
        errors
            .iter()
            .map(|p| p.message.as_str())
            .collect::<Vec<_>>()
            .join("; ")
    );
    let class = match errors.first().map(|p| p.kind) {
        Some(K::EmptyMesh) => py.get_type::<EmptyMeshError>(),
        Some(K::IndexOutOfRange) => py.get_type::<IndexOutOfRangeError>(),
        Some(K::RepeatedIndex) => py.get_type::<RepeatedIndexError>(),
        Some(K::DuplicateFace) => py.get_type::<DuplicateFaceError>(),
        Some(K::NonManifoldEdge) => py.get_type::<NonManifoldEdgeError>(),
        Some(K::NonManifoldVertex) => py.get_type::<NonManifoldVertexError>(),
        Some(K::InconsistentOrientation) => py.get_type::<InconsistentOrientationError>(),
        Some(K::NonFiniteCoordinate) => py.get_type::<NonFiniteCoordinateError>(),
        Some(K::ZeroAreaFace) => py.get_type::<ZeroAreaFaceError>(),
        _ => py.get_type::<MeshError>(),
    };
    let built = class.call1((message.clone(),)).and_then(|e| {
        e.setattr("problems", problem_list(py, inspection)?)?;
        Ok(PyErr::from_value(e))
    });
    built.unwrap_or_else(|_| MeshError::new_err(message))
}

/// Validates `(V, F)` and builds the mesh (the checks `icvt` makes on a file).
fn prepare(V: &Bound<'_, PyAny>, F: &Bound<'_, PyAny>) -> PyResult<Prepared> {
    let py = V.py();
    let positions = float_rows::<3>(V, "V")?;
    let faces = face_rows(F, "F")?;
    let soup = TriangleSoup::from_positions(&positions, faces);
    let inspection = halfedge::inspect(&soup);
    if !inspection.is_valid() {
        return Err(mesh_error(py, &inspection));
    }
    let unit = inspection.working_unit();
    let (mesh, geometry) = soup.to_mesh_in(unit).map_err(|e| {
        let err = MeshError::new_err(format!(
            "the mesh builder refused it: {e} (please report it)"
        ));
        let _ = err.value(py).setattr("problems", PyList::empty(py));
        err
    })?;
    Ok(Prepared {
        soup,
        mesh,
        geometry,
        unit,
    })
}

/// Surface points from a pair `(faces, barycentric)` of shapes `(k,)` and `(k, 3)`.
fn surface_points(mesh: &Mesh, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<SurfacePoint>> {
    let pair = obj.cast::<PyTuple>().map_err(|_| {
        ArrayError::new_err(format!(
            "{name}: expected a pair (faces, barycentric) of shapes (k,) and (k, 3)"
        ))
    })?;
    if pair.len() != 2 {
        return Err(ArrayError::new_err(format!(
            "{name}: expected a pair (faces, barycentric), got {} items",
            pair.len()
        )));
    }
    let (faces, shape) = int_values(&pair.get_item(0)?, &format!("{name}[0] (faces)"))?;
    if shape.len() != 1 {
        return Err(ArrayError::new_err(format!(
            "{name}[0] (faces): expected shape (k,), got {shape:?}"
        )));
    }
    let bary = float_rows::<3>(&pair.get_item(1)?, &format!("{name}[1] (barycentric)"))?;
    if bary.len() != faces.len() {
        return Err(ArrayError::new_err(format!(
            "{name}: {} faces but {} barycentric rows",
            faces.len(),
            bary.len()
        )));
    }
    faces
        .iter()
        .zip(&bary)
        .enumerate()
        .map(|(k, (&f, &b))| face_point(mesh, f, b, &format!("{name}: point {k}")))
        .collect()
}

/// The point of face `f` (checked to exist) at barycentric coordinates `b` (checked by
/// `SurfacePoint::new`); `what` names it in the message.
fn face_point(mesh: &Mesh, f: i64, b: [f64; 3], what: &str) -> PyResult<SurfacePoint> {
    let face = index_below(f, mesh.n_faces(), what, "face")?;
    SurfacePoint::new(mesh, FaceId(face), b)
        .map_err(|e| PointError::new_err(format!("{what}: {e}")))
}

/// `i` as an index below `n` of a `kind` ("face", "vertex"), or a `PointError`.
fn index_below(i: i64, n: usize, what: &str, kind: &str) -> PyResult<u32> {
    usize::try_from(i)
        .ok()
        .filter(|&i| i < n)
        .map(|i| i as u32)
        .ok_or_else(|| {
            PointError::new_err(format!(
                "{what}: {kind} {i} does not exist (the mesh has {n} of them)"
            ))
        })
}

/// The surface point at vertex `v`.
fn vertex_point(mesh: &Mesh, v: i64, name: &str) -> PyResult<SurfacePoint> {
    let vi = index_below(v, mesh.n_vertices(), name, "vertex")?;
    SurfacePoint::at_vertex(mesh, VertexId(vi))
        .ok_or_else(|| PointError::new_err(format!("{name}: vertex {v} is used by no face")))
}

/// Vertex sources from an int array of vertex ids.
fn vertex_points(mesh: &Mesh, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<SurfacePoint>> {
    let (ids, shape) = int_values(obj, name)?;
    if shape.len() > 1 {
        return Err(ArrayError::new_err(format!(
            "{name}: expected a 1-D array of vertex ids, got shape {shape:?}"
        )));
    }
    ids.iter().map(|&v| vertex_point(mesh, v, name)).collect()
}

/// One surface point: a vertex id, or a pair `(face, (b0, b1, b2))`.
fn one_point(mesh: &Mesh, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SurfacePoint> {
    if let Ok(v) = obj.extract::<i64>() {
        return vertex_point(mesh, v, name);
    }
    let (f, b): (i64, [f64; 3]) = obj.extract().map_err(|_| {
        ArrayError::new_err(format!(
            "{name}: expected a vertex id or a pair (face, (b0, b1, b2))"
        ))
    })?;
    face_point(mesh, f, b, name)
}

// ---------------------------------------------------------------------------------------
// Arrays out

/// A mesh `(V, F)` as arrays.
type Mesh2<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);
/// Distances and nearest sources.
type Nearest<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i64>>);
/// Vertex ids and their 2-D coordinates.
type VertexCoords<'py> = (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray2<f64>>);

/// An `(n, 3)` float64 array from rows.
fn rows_f64<'py>(py: Python<'py>, rows: &[[f64; 3]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    Array2::from_shape_vec((rows.len(), 3), flat)
        .expect("n rows of 3")
        .into_pyarray(py)
}

/// An `(n, 2)` float64 array from rows.
fn rows2_f64<'py>(py: Python<'py>, rows: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    Array2::from_shape_vec((rows.len(), 2), flat)
        .expect("n rows of 2")
        .into_pyarray(py)
}

/// An `(m, 3)` int64 array from triangles.
fn faces_i64<'py>(py: Python<'py>, faces: &[[u32; 3]]) -> Bound<'py, PyArray2<i64>> {
    let flat: Vec<i64> = faces.iter().flatten().map(|&i| i64::from(i)).collect();
    Array2::from_shape_vec((faces.len(), 3), flat)
        .expect("m rows of 3")
        .into_pyarray(py)
}

/// Points as `(faces, barycentric)` arrays.
fn point_arrays<'py>(
    py: Python<'py>,
    points: &[SurfacePoint],
) -> (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray2<f64>>) {
    let faces: Vec<i64> = points.iter().map(|p| i64::from(p.face.0)).collect();
    let bary: Vec<[f64; 3]> = points.iter().map(|p| p.bary).collect();
    (PyArray1::from_vec(py, faces), rows_f64(py, &bary))
}

/// A JSON value as the Python object `json.loads` gives.
fn json_to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(computation)?;
    py.import("json")?.getattr("loads")?.call1((text,))
}

/// A quality summary as a dict.
fn quality_dict<'py>(
    py: Python<'py>,
    q: &halfedge::quality::Quality,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("triangles", q.triangles)?;
    d.set_item("q_min", q.q_min)?;
    d.set_item("q_avg", q.q_avg)?;
    d.set_item("angle_min_deg", q.angle_min_deg)?;
    d.set_item("angle_avg_deg", q.angle_avg_deg)?;
    d.set_item("pct_angle_below_30", q.pct_angle_below_30)?;
    d.set_item("irregular_vertices", q.irregular_vertices)?;
    Ok(d)
}

// ---------------------------------------------------------------------------------------
// Files

/// `read_mesh(path) -> (V, F)`: a mesh file (OBJ, OFF, PLY, STL, glTF/GLB) as a float64
/// `(n, 3)` vertex array and an int64 `(m, 3)` face array, as stored (not validated:
/// `inspect` reports problems).
#[pyfunction]
fn read_mesh<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Mesh2<'py>> {
    let soup = released(py, || halfedge::io::read_path(&path))?.map_err(|e| {
        let err = MeshFileError::new_err(e.to_string());
        let _ = err.value(py).setattr("kind", read_error_kind(&e));
        err
    })?;
    if soup.dim != 3 {
        let err = MeshFileError::new_err(format!(
            "{}: {} coordinates per vertex (read_mesh gives 3-D meshes)",
            path.display(),
            soup.dim
        ));
        let _ = err.value(py).setattr("kind", "unsupported");
        return Err(err);
    }
    let rows: Vec<[f64; 3]> = soup
        .coords
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    Ok((rows_f64(py, &rows), faces_i64(py, &soup.faces)))
}

/// The kind name of a read error.
fn read_error_kind(e: &halfedge::io::ReadError) -> &'static str {
    use halfedge::io::ReadError as R;
    match e {
        R::Io { .. } => "io",
        R::UnknownFormat { .. } => "unknown_format",
        R::Parse { .. } => "parse_error",
        R::Truncated { .. } => "truncated_file",
        R::Unsupported { .. } => "unsupported",
        _ => "read_error",
    }
}

/// `write_mesh(path, V, F)`: writes OBJ, PLY or glTF/GLB (by the extension), atomically
/// (a failed write leaves no file behind).
#[pyfunction]
fn write_mesh(
    py: Python<'_>,
    path: std::path::PathBuf,
    V: &Bound<'_, PyAny>,
    F: &Bound<'_, PyAny>,
) -> PyResult<()> {
    let positions: Vec<glam::DVec3> = float_rows::<3>(V, "V")?
        .into_iter()
        .map(glam::DVec3::from_array)
        .collect();
    let faces = face_rows(F, "F")?;
    faces_within(&faces, positions.len())?;
    released(py, || {
        halfedge::io::write_path(
            &path,
            &positions,
            &faces,
            &halfedge::io::Attributes::default(),
        )
    })?
    .map_err(|e| {
        let err = MeshFileError::new_err(e.to_string());
        let _ = err.value(py).setattr("kind", "write");
        err
    })
}

/// `inspect(V, F) -> dict`: the topology report of `icvt info --json` (counts, components,
/// boundary loops, Euler characteristic, genus, manifold, problems) for arrays.
#[pyfunction]
fn inspect<'py>(
    py: Python<'py>,
    V: &Bound<'py, PyAny>,
    F: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let positions = float_rows::<3>(V, "V")?;
    let faces = face_rows(F, "F")?;
    let soup = TriangleSoup::from_positions(&positions, faces);
    let (inspection, geometry) = released(py, || {
        let inspection = halfedge::inspect(&soup);
        let geometry = inspection
            .is_valid()
            .then(|| soup.to_mesh().ok().map(|(_, g)| g))
            .flatten();
        (inspection, geometry)
    })?;
    let report = halfedge::info::MeshReport::new(
        "<arrays>".to_string(),
        Some(&soup),
        &inspection,
        None,
        geometry.as_ref(),
    );
    json_to_py(py, &serde_json::to_value(&report).map_err(computation)?)
}

/// `quality(V, F) -> dict`: the triangle quality of `icvt quality` (Q with p the
/// half-perimeter, smallest angles, irregular vertices).
#[pyfunction]
fn quality<'py>(
    py: Python<'py>,
    V: &Bound<'py, PyAny>,
    F: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let positions = float_rows::<3>(V, "V")?;
    let faces = face_rows(F, "F")?;
    faces_within(&faces, positions.len())?;
    let q = released(py, || halfedge::quality::mesh_quality(&positions, &faces))?;
    quality_dict(py, &q)
}

// ---------------------------------------------------------------------------------------
// Geodesics

/// The ICH solver of a mesh, kept beside the mesh it borrows.
type Solver<'a> = ich::GeodesicSolver<'a>;

self_cell::self_cell!(
    /// A prepared mesh and its geodesic solver (tables and work buffers), built once.
    struct SolverCell {
        owner: Box<Prepared>,
        #[covariant]
        dependent: Solver,
    }
);

/// Exact geodesic distances on one mesh (ICH window propagation): the mesh is validated
/// and the solver's tables built once; every query reuses them.
#[pyclass(module = "icvt")]
struct GeodesicSolver {
    cell: SolverCell,
    /// The field of the last `distance` call (windows kept, for `distance_at`).
    last: Option<ich::DistanceField>,
}

impl GeodesicSolver {
    /// The prepared mesh.
    fn prepared(&self) -> &Prepared {
        self.cell.borrow_owner()
    }

    /// Propagates from `sources` with kept windows (out to `max_distance`).
    fn solve(
        &mut self,
        py: Python<'_>,
        sources: &[SurfacePoint],
        max_distance: f64,
    ) -> PyResult<ich::DistanceField> {
        let cell = &mut self.cell;
        released(py, || {
            cell.with_dependent_mut(|_, solver| {
                let options = ich::Options {
                    keep_windows: true,
                    max_distance,
                    ..ich::Options::default()
                };
                solver.solve(sources, &options)
            })
        })?
        .map_err(|e| PointError::new_err(e.to_string()))
    }
}

#[pymethods]
impl GeodesicSolver {
    /// `GeodesicSolver(V, F)`: validates the mesh (raising a `MeshError` subclass naming
    /// the problem) and keeps it for the queries.
    #[new]
    fn new(V: &Bound<'_, PyAny>, F: &Bound<'_, PyAny>) -> PyResult<Self> {
        let prepared = Box::new(prepare(V, F)?);
        Ok(GeodesicSolver {
            cell: SolverCell::new(prepared, |m| ich::GeodesicSolver::new(&m.mesh, &m.geometry)),
            last: None,
        })
    }

    /// `distance(vertices=None, points=None) -> (dist, nearest)`: exact distance from every
    /// vertex to the nearest source (`inf` where none is reachable) and that source's index
    /// (`-1` where none), sources being `vertices` (vertex ids) followed by `points` (a pair
    /// `(faces, barycentric)`).
    #[pyo3(signature = (vertices=None, points=None))]
    fn distance<'py>(
        &mut self,
        py: Python<'py>,
        vertices: Option<&Bound<'py, PyAny>>,
        points: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Nearest<'py>> {
        let mesh = &self.prepared().mesh;
        let mut sources = Vec::new();
        if let Some(v) = vertices {
            sources.extend(vertex_points(mesh, v, "vertices")?);
        }
        if let Some(p) = points {
            sources.extend(surface_points(mesh, p, "points")?);
        }
        if sources.is_empty() {
            return Err(ArrayError::new_err(
                "distance: give at least one source (vertices or points)",
            ));
        }
        let n_vertices = mesh.n_vertices();
        let field = self.solve(py, &sources, f64::INFINITY)?;
        let unit = self.prepared().unit;
        let dist: Vec<f64> = field.distances().iter().map(|d| d * unit).collect();
        let nearest: Vec<i64> = (0..n_vertices)
            .map(|v| {
                field
                    .nearest_source(VertexId(v as u32))
                    .map_or(-1, |k| k as i64)
            })
            .collect();
        self.last = Some(field);
        Ok((
            PyArray1::from_vec(py, dist),
            PyArray1::from_vec(py, nearest),
        ))
    }

    /// `distance_at(points) -> (dist, nearest)`: the exact distance at surface points
    /// `(faces, barycentric)` to the sources of the last `distance` call, and their nearest
    /// source (`inf` and `-1` where none is reachable).
    fn distance_at<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Nearest<'py>> {
        let m = self.prepared();
        let Some(field) = &self.last else {
            return Err(PyRuntimeError::new_err(
                "distance_at: call distance(...) first (it sets the sources)",
            ));
        };
        let pts = surface_points(&m.mesh, points, "points")?;
        let answers: Vec<Option<ich::PointQuery>> = released(py, || {
            pts.iter()
                .map(|p| field.query(&m.mesh, &m.geometry, p))
                .collect()
        })?;
        let dist = answers
            .iter()
            .map(|a| a.as_ref().map_or(f64::INFINITY, |q| q.distance * m.unit))
            .collect();
        let nearest = answers
            .iter()
            .map(|a| a.as_ref().map_or(-1, |q| q.source as i64))
            .collect();
        Ok((
            PyArray1::from_vec(py, dist),
            PyArray1::from_vec(py, nearest),
        ))
    }

    /// `path(source, target) -> (m, 3)`: the exact geodesic from `source` to `target` (each
    /// a vertex id or a pair `(face, (b0, b1, b2))`) as a polyline of its edge crossings
    /// and vertices, from source to target.
    fn path<'py>(
        &mut self,
        py: Python<'py>,
        source: &Bound<'py, PyAny>,
        target: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = self.prepared();
        let s = one_point(&m.mesh, source, "source")?;
        let t = one_point(&m.mesh, target, "target")?;
        let field = self.solve(py, &[s], f64::INFINITY)?;
        let m = self.prepared();
        let path = released(py, || field.path(&m.mesh, &m.geometry, &t))?.ok_or_else(|| {
            PointError::new_err("path: the target is not reachable from the source")
        })?;
        let positions = m.positions();
        let rows: Vec<[f64; 3]> = path
            .points
            .iter()
            .rev()
            .map(|p| p.position(&m.mesh, &positions).to_array())
            .collect();
        Ok(rows_f64(py, &rows))
    }

    /// `log_map(point, radius) -> (vertex_ids, coords)`: the discrete log map of `point` (a
    /// vertex id or `(face, (b0, b1, b2))`): every vertex within geodesic distance
    /// `radius` (`inf` for the whole component) and its `(k, 2)` tangent coordinates,
    /// exact (the geodesic's length and departure direction).
    fn log_map<'py>(
        &mut self,
        py: Python<'py>,
        point: &Bound<'py, PyAny>,
        radius: f64,
    ) -> PyResult<VertexCoords<'py>> {
        let m = self.prepared();
        if !(radius >= 0.0) {
            return Err(ArrayError::new_err(format!(
                "log_map: radius {radius} (must be >= 0, or inf)"
            )));
        }
        let center = one_point(&m.mesh, point, "point")?;
        let unit = m.unit;
        let cell = &mut self.cell;
        let (ids, coords): (Vec<i64>, Vec<[f64; 2]>) = released(py, || {
            cell.with_dependent_mut(|m, solver| {
                expmap::LogMap::with_solver(solver, &m.geometry, &center, radius / unit).map(
                    |log| {
                        log.vertices()
                            .map(|(v, x)| (i64::from(v.0), [x[0] * unit, x[1] * unit]))
                            .unzip()
                    },
                )
            })
        })?
        .map_err(|e| PointError::new_err(e.to_string()))?;
        Ok((PyArray1::from_vec(py, ids), rows2_f64(py, &coords)))
    }
}

/// `geodesic_distance(V, F, sources) -> dist`: exact distance from every vertex to the
/// nearest of the `sources` (vertex ids), in one call.
#[pyfunction]
fn geodesic_distance<'py>(
    py: Python<'py>,
    V: &Bound<'py, PyAny>,
    F: &Bound<'py, PyAny>,
    sources: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let m = prepare(V, F)?;
    let src = vertex_points(&m.mesh, sources, "sources")?;
    if src.is_empty() {
        return Err(ArrayError::new_err("sources: give at least one vertex id"));
    }
    let field = released(py, || {
        ich::GeodesicSolver::new(&m.mesh, &m.geometry).solve(&src, &ich::Options::default())
    })?
    .map_err(computation)?;
    let dist = field.distances().iter().map(|d| d * m.unit).collect();
    Ok(PyArray1::from_vec(py, dist))
}

// ---------------------------------------------------------------------------------------
// Voronoi and remesh

/// How `n_sites` sites are placed: as `icvt remesh --sites N` (uniform by area, shared out
/// over the components with at least 4 per closed one) or as `icvt voronoi --sites N`
/// (uniform by area over the whole mesh).
#[derive(Clone, Copy)]
enum Placement {
    Remesh,
    Voronoi,
}

/// The most sites a call places.
const MAX_SITES: i64 = 10_000_000;

/// The sites: given `(faces, barycentric)`, or `n` placed at random from `seed` as
/// `placement` says; at least `least`.
fn sites_of(
    m: &Prepared,
    sites: Option<&Bound<'_, PyAny>>,
    n_sites: Option<i64>,
    seed: u64,
    placement: Placement,
    least: usize,
) -> PyResult<Vec<SurfacePoint>> {
    let out = match (sites, n_sites) {
        (Some(_), Some(_)) => {
            return Err(ArrayError::new_err(
                "give sites or a number of sites (n_sites, edge_length), not both",
            ));
        }
        (Some(s), None) => surface_points(&m.mesh, s, "sites")?,
        (None, Some(n)) => {
            if !(least as i64..=MAX_SITES).contains(&n) {
                return Err(ArrayError::new_err(format!(
                    "n_sites {n}: must be from {least} to {MAX_SITES}"
                )));
            }
            match placement {
                Placement::Remesh => cvt_opt::init::starting_sites(
                    &m.mesh,
                    &m.geometry,
                    n as usize,
                    cvt_opt::init::Init::Random,
                    seed,
                )
                .map_err(computation)?,
                Placement::Voronoi => {
                    halfedge::sampling::random_sites(&m.mesh, &m.geometry, n as usize, seed)
                }
            }
        }
        (None, None) => return Err(ArrayError::new_err("give sites or n_sites")),
    };
    if out.len() < least {
        return Err(ArrayError::new_err(format!(
            "sites: at least {least} are needed"
        )));
    }
    Ok(out)
}

/// The dual's problems as sentences.
fn dual_problems(dual: &gvd::Dual) -> Vec<String> {
    dual.problems.iter().map(|p| format!("{p:?}")).collect()
}

/// `voronoi(V, F, sites=None, n_sites=None, seed=0) -> (cell, areas, (V2, F2), problems)`:
/// the exact geodesic Voronoi diagram of the sites (`(faces, barycentric)`, or `n_sites`
/// random ones from `seed`): per vertex its cell (`-1` unreached), per cell its area, the
/// dual triangulation (site positions, triangles of site indices) and its problems.
#[pyfunction]
#[pyo3(signature = (V, F, sites=None, n_sites=None, seed=0))]
#[allow(clippy::type_complexity)]
fn voronoi<'py>(
    py: Python<'py>,
    V: &Bound<'py, PyAny>,
    F: &Bound<'py, PyAny>,
    sites: Option<&Bound<'py, PyAny>>,
    n_sites: Option<i64>,
    seed: u64,
) -> PyResult<(
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
    (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>),
    Vec<String>,
)> {
    let m = prepare(V, F)?;
    let sites = sites_of(&m, sites, n_sites, seed, Placement::Voronoi, 1)?;
    let diagram = released(py, || {
        let options = ich::Options {
            keep_windows: true,
            ..ich::Options::default()
        };
        let field = ich::GeodesicSolver::new(&m.mesh, &m.geometry)
            .solve(&sites, &options)
            .map_err(computation)?;
        gvd::compute(&m.mesh, &m.geometry, &field, &gvd::Options::default()).map_err(computation)
    })??;
    let dual = diagram.dual();
    let cell: Vec<i64> = diagram
        .vertex_cell
        .iter()
        .map(|&c| {
            if c == gvd::UNREACHED {
                -1
            } else {
                i64::from(c)
            }
        })
        .collect();
    let u2 = m.unit * m.unit;
    let areas: Vec<f64> = diagram.cells.iter().map(|c| c.area * u2).collect();
    let positions = m.positions();
    let site_pos: Vec<[f64; 3]> = diagram
        .sites
        .iter()
        .map(|s| s.position(&m.mesh, &positions).to_array())
        .collect();
    Ok((
        PyArray1::from_vec(py, cell),
        PyArray1::from_vec(py, areas),
        (rows_f64(py, &site_pos), faces_i64(py, &dual.triangles)),
        dual_problems(&dual),
    ))
}

/// The optimisers of a method name.
fn methods_of(method: &str) -> PyResult<Vec<Method>> {
    Ok(match method {
        "lloyd" => vec![Method::Lloyd],
        "lbfgs" => vec![Method::Lbfgs],
        "both" => vec![Method::Lloyd, Method::Lbfgs],
        other => {
            return Err(ArrayError::new_err(format!(
                "method {other:?}: expected \"lbfgs\", \"lloyd\" or \"both\""
            )));
        }
    })
}

/// A per-vertex density array or `"curvature"`.
fn density_of(m: &Prepared, density: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<f64>>> {
    let Some(d) = density else {
        return Ok(None);
    };
    if let Ok(s) = d.extract::<String>() {
        // "curvature" or "curvature:EXP", as the CLI's --density.
        let exp = match s.strip_prefix("curvature") {
            Some("") => Some(1.0),
            Some(rest) => rest
                .strip_prefix(':')
                .and_then(|e| e.parse::<f64>().ok())
                .filter(|e| e.is_finite()),
            None => None,
        };
        return match exp {
            Some(e) => Ok(Some(cvt_opt::density::curvature_density(
                &m.mesh,
                &m.geometry,
                e,
            ))),
            None => Err(ArrayError::new_err(format!(
                "density {s:?}: expected \"curvature\", \"curvature:EXP\" (EXP a finite \
                 number) or an array of one value per vertex"
            ))),
        };
    }
    let (values, shape) = flat_values::<f64, f64, f32>(d, "density", b'f', "float32 or float64")?;
    if shape != [m.mesh.n_vertices()] {
        return Err(ArrayError::new_err(format!(
            "density: expected shape ({},) (one value per vertex), got {shape:?}",
            m.mesh.n_vertices(),
        )));
    }
    if let Some((i, x)) = values
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && **x >= 0.0))
    {
        return Err(ArrayError::new_err(format!(
            "density: value {x} at vertex {i} (must be finite and >= 0)"
        )));
    }
    if !values.iter().any(|&x| x > 0.0) {
        return Err(ArrayError::new_err(
            "density: every value is 0 (at least one must be > 0)",
        ));
    }
    Ok(Some(values))
}

/// `remesh(V, F, n_sites=None, sites=None, edge_length=None, method="lbfgs", seed=0,
/// max_iter=None, tol=None, density=None, fix_topology=False, threads=None,
/// progress=False, boundary="keep", creases=None) -> (V2, F2, report)`: the remesh `icvt remesh`
/// makes, with its defaults: the dual of the intrinsic CVT of the sites (vertices at the
/// final sites, in the input's units) and a report dict. `creases=ANGLE` keeps the edges
/// whose dihedral angle exceeds ANGLE degrees as edge chains, as `--creases ANGLE` does. A run whose estimated memory is above 90% of
/// the machine's is refused before any work (`IcvtError`), as the CLI does.
#[pyfunction]
#[pyo3(signature = (
    V, F, n_sites=None, sites=None, edge_length=None, method="lbfgs", seed=0,
    max_iter=None, tol=None, density=None, fix_topology=false, threads=None, progress=false,
    boundary="keep", creases=None
))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn remesh<'py>(
    py: Python<'py>,
    V: &Bound<'py, PyAny>,
    F: &Bound<'py, PyAny>,
    n_sites: Option<i64>,
    sites: Option<&Bound<'py, PyAny>>,
    edge_length: Option<f64>,
    method: &str,
    seed: u64,
    max_iter: Option<usize>,
    tol: Option<f64>,
    density: Option<&Bound<'py, PyAny>>,
    fix_topology: bool,
    threads: Option<usize>,
    progress: bool,
    boundary: &str,
    creases: Option<f64>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<i64>>,
    Bound<'py, PyDict>,
)> {
    let t0 = std::time::Instant::now();
    let keep = match boundary {
        "keep" => true,
        "free" => false,
        other => {
            return Err(ArrayError::new_err(format!(
                "boundary {other:?}: \"keep\" or \"free\""
            )));
        }
    };
    if let Some(a) = creases
        && !(a > 0.0 && a < 180.0)
    {
        return Err(ArrayError::new_err(format!(
            "creases {a}: the dihedral angle must be strictly between 0 and 180 degrees"
        )));
    }
    let m = prepare(V, F)?;
    let positions = m.positions();
    let features = cvt_opt::boundary::Features {
        loops: keep,
        creases: creases.map(|angle_deg| cvt_opt::boundary::Creases {
            positions: &positions,
            angle_deg,
        }),
    };
    let kept = keep || creases.is_some();
    let n_sites = match (n_sites, edge_length) {
        (Some(_), Some(_)) => {
            return Err(ArrayError::new_err("give n_sites or edge_length, not both"));
        }
        (_, Some(_)) if sites.is_some() => {
            return Err(ArrayError::new_err(
                "give sites or a number of sites (n_sites, edge_length), not both",
            ));
        }
        (None, Some(l)) => {
            if !(l.is_finite() && l > 0.0) {
                return Err(ArrayError::new_err(format!(
                    "edge_length {l:e}: must be a finite length > 0"
                )));
            }
            let n = cvt_opt::init::sites_for_edge_length(l / m.unit, m.geometry.total_area());
            if !(2.0..=MAX_SITES as f64).contains(&n) {
                return Err(ArrayError::new_err(format!(
                    "edge_length {l:e}: gives {n:e} sites (2 to 10^7 are possible)"
                )));
            }
            Some(n as i64)
        }
        (n, None) => n,
    };
    let density = density_of(&m, density)?;
    let methods = methods_of(method)?;
    let max_iterations = max_iter.unwrap_or(200);
    if max_iterations > 100_000 {
        return Err(ArrayError::new_err(format!(
            "max_iter {max_iterations} (at most 100000)"
        )));
    }
    if let Some(t) = tol
        && !(t.is_finite() && t >= 0.0)
    {
        return Err(ArrayError::new_err(format!(
            "tol {t}: must be finite and >= 0"
        )));
    }
    if let Some(t) = threads
        && !(1..=1024).contains(&t)
    {
        return Err(ArrayError::new_err(format!(
            "threads {t}: must be from 1 to 1024"
        )));
    }
    let (start, loops) = match (sites, n_sites) {
        (None, Some(n)) if kept && (2..=MAX_SITES).contains(&n) => {
            let st = cvt_opt::boundary::starting_sites_with(
                &m.mesh,
                &m.geometry,
                n as usize,
                cvt_opt::init::Init::Random,
                seed,
                density.as_deref(),
                features,
            )
            .map_err(computation)?;
            if let (Some(k), Some(_)) = (st.too_few, creases) {
                return Err(ArrayError::new_err(format!(
                    "n_sites {n}: the boundary loops and creases take {k} sites at this \
                     spacing; ask for more sites, or give creases=None"
                )));
            }
            if let Some(k) = st.too_few {
                PyErr::warn(
                    py,
                    &py.get_type::<pyo3::exceptions::PyUserWarning>(),
                    &std::ffi::CString::new(format!(
                        "icvt.remesh: n_sites {n} is too few to keep the boundary loops (they \
                         take {k} sites at this spacing): every site moves freely, as with \
                         boundary=\"free\""
                    ))
                    .unwrap_or_default(),
                    1,
                )?;
            }
            (st.sites, st.boundary)
        }
        _ => {
            let s = sites_of(&m, sites, n_sites, seed, Placement::Remesh, 2)?;
            let b = kept
                .then(|| cvt_opt::boundary::for_sites_with(&m.mesh, &m.geometry, &s, features))
                .flatten();
            (s, b)
        }
    };
    let limit = cvt_opt::memory::total_memory_bytes().map(|t| t / 10 * 9);
    if let Some(limit) = limit {
        let estimate = cvt_opt::memory::estimate_bytes(m.mesh.n_faces(), start.len());
        if estimate > limit {
            return Err(IcvtError::new_err(format!(
                "{} sites on {} faces: a remesh is estimated to need about {:.0} MB, more \
                 than the memory limit of {:.0} MB (90% of this machine's memory); use fewer \
                 sites or a coarser mesh",
                start.len(),
                m.mesh.n_faces(),
                estimate as f64 / 1e6,
                limit as f64 / 1e6
            )));
        }
    }
    let cancel = cvt_opt::Cancel::new();
    let options = Options {
        method: methods[methods.len() - 1],
        center: cvt_opt::Center::Area,
        max_iterations,
        tolerance: tol,
        plateau: Some(cvt_opt::DEFAULT_PLATEAU),
        coarse_chord: Some(cvt_opt::DEFAULT_COARSE_CHORD),
        time_budget: None,
        max_resident: limit,
        cancel: Some(cancel.clone()),
        density,
        boundary: loops.clone(),
        ..Options::default()
    };
    let remesher = Remesher::new(&m.mesh, &m.geometry)
        .options(options)
        .methods(&methods)
        .fix_topology(fix_topology);
    // The remesh runs on a worker thread (in a pool of `threads` when given) while this,
    // Python's thread, looks for Ctrl-C every 50 ms, taking the GIL back only for that;
    // a signal triggers the run's cancel token (it stops after the current iteration).
    // The worker takes the GIL for the progress lines.
    let run = || {
        remesher.run_observed(&start, |step| {
            if progress {
                let it = step.iteration;
                let line = format!(
                    "icvt remesh: {:?} evaluation {} energy {:.6e} |g| {:.2e}\n",
                    step.method, it.evaluations, it.energy, it.grad_norm
                );
                Python::attach(|py| {
                    let _ = py
                        .import("sys")
                        .and_then(|s| s.getattr("stderr"))
                        .and_then(|e| e.call_method1("write", (line,)));
                });
            }
        })
    };
    let mut interrupted: Option<PyErr> = None;
    let result = py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| match threads {
                Some(n) => rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| e.to_string())
                    .map(|pool| pool.install(run)),
                None => Ok(run()),
            });
            let mut polls = 0u32;
            while !worker.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(5));
                polls += 1;
                if polls.is_multiple_of(10)
                    && interrupted.is_none()
                    && let Some(e) = Python::attach(|py| py.check_signals().err())
                {
                    cancel.cancel();
                    interrupted = Some(e);
                }
            }
            worker.join().unwrap_or_else(|_| {
                Err("internal error: the remesh panicked (please report it)".to_string())
            })
        })
    });
    if let Some(e) = interrupted {
        // The KeyboardInterrupt (or other exception) the signal check raised.
        return Err(e);
    }
    let remeshed = result
        .map_err(ComputationError::new_err)?
        .map_err(computation)?;
    let out = remeshed.outcome();
    if out.stop == cvt_opt::StopReason::MemoryLimit {
        let warnings = py.import("warnings")?;
        warnings.call_method1(
            "warn",
            (
                "icvt.remesh stopped at the memory limit (90% of the machine's memory): the \
              result is the sites so far",
            ),
        )?;
    }
    let mut dual = out.last.diagram.dual();
    if let Some(b) = &loops {
        cvt_opt::boundary::close_boundary_gaps(
            &mut dual.triangles,
            &b.on_loops(&m.mesh, &out.sites),
        );
    }
    let site_pos: Vec<[f64; 3]> = out
        .sites
        .iter()
        .map(|s| s.position(&m.mesh, &positions).to_array())
        .collect();
    let q = halfedge::quality::mesh_quality(&site_pos, &dual.triangles);
    let report = report_dict(py, &m, &remeshed, &dual, &q, &site_pos, t0)?;
    // As the CLI's report: no "boundary" on a closed mesh whose creases alone are kept.
    match loops.as_ref().filter(|b| b.n_loops() > 0) {
        Some(b) => {
            let bd = PyDict::new(py);
            bd.set_item("loops", b.n_loops())?;
            bd.set_item(
                "sites",
                b.on_loops(&m.mesh, &start).iter().filter(|&&x| x).count(),
            )?;
            bd.set_item("corners", b.corners().count())?;
            report.set_item("boundary", bd)?;
        }
        None => report.set_item("boundary", py.None())?,
    }
    match (creases, &loops) {
        (None, _) => report.set_item("creases", py.None())?,
        (Some(angle), b) => {
            let cd = PyDict::new(py);
            cd.set_item("angle_deg", angle)?;
            cd.set_item("edges", b.as_ref().map_or(0, |b| b.n_crease_edges()))?;
            cd.set_item("curves", b.as_ref().map_or(0, |b| b.n_creases()))?;
            cd.set_item(
                "corners",
                b.as_ref().map_or(0, |b| b.crease_corners().count()),
            )?;
            cd.set_item(
                "sites",
                b.as_ref().map_or(0, |b| {
                    b.on_creases(&m.mesh, &start).iter().filter(|&&x| x).count()
                }),
            )?;
            report.set_item("creases", cd)?;
        }
    }
    Ok((
        rows_f64(py, &site_pos),
        faces_i64(py, &dual.triangles),
        report,
    ))
}

/// The report of a remesh: the library outcome's fields as arrays and values.
fn report_dict<'py>(
    py: Python<'py>,
    m: &Prepared,
    remeshed: &cvt_opt::Remesh,
    dual: &gvd::Dual,
    q: &halfedge::quality::Quality,
    site_pos: &[[f64; 3]],
    t0: std::time::Instant,
) -> PyResult<Bound<'py, PyDict>> {
    let out = remeshed.outcome();
    let d = PyDict::new(py);
    let (faces, bary) = point_arrays(py, &out.sites);
    d.set_item("sites_face", faces)?;
    d.set_item("sites_bary", bary)?;
    d.set_item("sites_position", rows_f64(py, site_pos))?;
    let its = &out.iterations;
    let col = |f: &dyn Fn(&cvt_opt::Iteration) -> f64| -> Vec<f64> { its.iter().map(f).collect() };
    d.set_item("energy", PyArray1::from_vec(py, col(&|i| i.energy)))?;
    d.set_item("grad_norm", PyArray1::from_vec(py, col(&|i| i.grad_norm)))?;
    d.set_item(
        "displacement",
        PyArray1::from_vec(py, col(&|i| i.displacement)),
    )?;
    d.set_item(
        "evaluations",
        PyArray1::from_vec(py, its.iter().map(|i| i.evaluations as i64).collect()),
    )?;
    d.set_item(
        "coarse",
        PyArray1::from_vec(py, its.iter().map(|i| i.coarse).collect()),
    )?;
    let times = PyDict::new(py);
    times.set_item(
        "geodesic",
        PyArray1::from_vec(py, col(&|i| i.time_s.geodesic)),
    )?;
    times.set_item(
        "diagram",
        PyArray1::from_vec(py, col(&|i| i.time_s.diagram)),
    )?;
    times.set_item(
        "centers",
        PyArray1::from_vec(py, col(&|i| i.time_s.centers)),
    )?;
    d.set_item("time_s", times)?;
    d.set_item(
        "method",
        remeshed
            .runs
            .last()
            .map_or_else(String::new, |r| format!("{:?}", r.method).to_lowercase()),
    )?;
    d.set_item("stop_reason", out.stop.name())?;
    d.set_item("converged", out.converged)?;
    d.set_item("iterations", its.len().saturating_sub(1))?;
    d.set_item("diagram_evaluations", out.diagram_evaluations)?;
    d.set_item("sites_added", remeshed.sites_added)?;
    let dups = PyList::empty(py);
    for dup in &remeshed.duplicates {
        let e = PyDict::new(py);
        e.set_item("index", dup.index)?;
        e.set_item("same_as", dup.same_as)?;
        dups.append(e)?;
    }
    d.set_item("duplicates_merged", dups)?;
    d.set_item("quality", quality_dict(py, q)?)?;
    let du = PyDict::new(py);
    du.set_item("vertices", dual.vertices)?;
    du.set_item("faces", dual.triangles.len())?;
    du.set_item("genus", dual.genus)?;
    du.set_item("manifold", dual.manifold)?;
    du.set_item("closed", dual.closed)?;
    du.set_item("problems", dual_problems(dual))?;
    d.set_item("dual", du)?;
    d.set_item("input_unit", m.unit)?;
    // The optimisation's wall time, as the CLI report's `time_s.optimise`.
    d.set_item("run_s", remeshed.runs.last().map_or(0.0, |r| r.seconds))?;
    d.set_item("total_s", t0.elapsed().as_secs_f64())?;
    Ok(d)
}

/// Exact geodesics, geodesic Voronoi diagrams and intrinsic CVT remeshing on NumPy arrays.
///
/// Meshes are `(V, F)` pairs: `V` a float32/float64 `(n, 3)` array of vertex positions, `F`
/// an int32/int64 `(m, 3)` array of counter-clockwise vertex indices. Surface points are
/// vertex ids or `(faces, barycentric)` pairs of shapes `(k,)` and `(k, 3)`. See the type
/// stubs (`icvt.pyi`) for every function.
#[pymodule]
fn icvt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(read_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(write_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(quality, m)?)?;
    m.add_function(wrap_pyfunction!(geodesic_distance, m)?)?;
    m.add_function(wrap_pyfunction!(voronoi, m)?)?;
    m.add_function(wrap_pyfunction!(remesh, m)?)?;
    m.add_class::<GeodesicSolver>()?;
    m.add("IcvtError", py.get_type::<IcvtError>())?;
    m.add("ArrayError", py.get_type::<ArrayError>())?;
    m.add("MeshFileError", py.get_type::<MeshFileError>())?;
    m.add("PointError", py.get_type::<PointError>())?;
    m.add("MeshError", py.get_type::<MeshError>())?;
    m.add("EmptyMeshError", py.get_type::<EmptyMeshError>())?;
    m.add(
        "IndexOutOfRangeError",
        py.get_type::<IndexOutOfRangeError>(),
    )?;
    m.add("RepeatedIndexError", py.get_type::<RepeatedIndexError>())?;
    m.add("DuplicateFaceError", py.get_type::<DuplicateFaceError>())?;
    m.add(
        "NonManifoldEdgeError",
        py.get_type::<NonManifoldEdgeError>(),
    )?;
    m.add(
        "NonManifoldVertexError",
        py.get_type::<NonManifoldVertexError>(),
    )?;
    m.add(
        "InconsistentOrientationError",
        py.get_type::<InconsistentOrientationError>(),
    )?;
    m.add(
        "NonFiniteCoordinateError",
        py.get_type::<NonFiniteCoordinateError>(),
    )?;
    m.add("ZeroAreaFaceError", py.get_type::<ZeroAreaFaceError>())?;
    m.add("ComputationError", py.get_type::<ComputationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
