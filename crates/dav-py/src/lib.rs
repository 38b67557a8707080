//! The private extension module `dav._core`: thin bindings over dav-core.
//!
//! Arrays cross the boundary whole (one call per batch); every core error becomes a
//! `ValueError`. The public, validated API lives in the Python package `dav.learn`.

mod body;

use dav_core::amnesic::{Amnesic, AmnesicScatter};
use dav_core::arcs::ArcCheck;
use dav_core::ccipca::Ccipca;
use dav_core::crowd::{Crowd, Walker};
use dav_core::geometry::SegmentIndex;
use dav_core::ihdr::{IhdrParams, LeafModel, Tree};
use dav_core::kinematic::{Base, Motion};
use dav_core::planner::{CostToGo, Grid};
use dav_core::teacher::Teacher;
use dav_core::Error;
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
    ToPyArray,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

/// The values of a C-contiguous matrix with `cols` columns, or a ValueError naming `what`.
fn matrix<'a>(a: &'a PyReadonlyArray2<'_, f64>, cols: usize, what: &str) -> PyResult<&'a [f64]> {
    let shape = a.shape();
    if shape[1] != cols {
        return Err(PyValueError::new_err(format!(
            "{what} must have {cols} columns, got {}",
            shape[1]
        )));
    }
    slice2(a, what)
}

fn err(e: Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn slice1<'a>(a: &'a PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{what} must be C-contiguous")))
}

fn slice2<'a>(a: &'a PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{what} must be C-contiguous")))
}

fn flags(a: &PyReadonlyArray2<'_, bool>, what: &str) -> PyResult<Vec<bool>> {
    Ok(a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{what} must be C-contiguous")))?
        .to_vec())
}

fn schedule(n1: f64, n2: f64, b: f64, d: f64) -> PyResult<Amnesic> {
    Amnesic::new(n1, n2, b, d).map_err(err)
}

/// The core's version, commit and profile, e.g. "0.1.0 3f2a9c1b7d4e release".
#[pyfunction]
fn build_info() -> String {
    let profile = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    format!(
        "{} {} {profile}",
        env!("CARGO_PKG_VERSION"),
        env!("DAV_GIT_HASH")
    )
}

/// Weights ((n-1-mu)/n, (1+mu)/n) of the n-th sample under the schedule (eq. 3.13).
#[pyfunction]
fn amnesic_weights(n: u64, n1: f64, n2: f64, b: f64, d: f64) -> PyResult<(f64, f64)> {
    if n == 0 {
        return Err(PyValueError::new_err("sample index n starts at 1"));
    }
    Ok(schedule(n1, n2, b, d)?.weights(n))
}

/// An amnesic mean and scatter matrix (eqs. 3.11, 3.12).
#[pyclass(module = "dav._core")]
struct AmnesicStats {
    inner: AmnesicScatter,
    schedule: Amnesic,
}

#[pymethods]
impl AmnesicStats {
    #[new]
    fn new(dim: usize, n1: f64, n2: f64, b: f64, d: f64) -> PyResult<Self> {
        if dim == 0 {
            return Err(PyValueError::new_err("dim must be at least 1"));
        }
        Ok(AmnesicStats {
            inner: AmnesicScatter::new(dim),
            schedule: schedule(n1, n2, b, d)?,
        })
    }

    fn update_many(&mut self, xs: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let dim = self.inner.mean.mean.len();
        for row in matrix(&xs, dim, "X")?.chunks(dim) {
            self.inner.update(row, &self.schedule);
        }
        Ok(())
    }

    #[getter]
    fn n(&self) -> u64 {
        self.inner.mean.n
    }

    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.mean.mean.to_pyarray(py)
    }

    #[getter]
    fn scatter<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let d = self.inner.mean.mean.len();
        self.inner.scatter.to_pyarray(py).reshape([d, d])
    }
}

/// CCIPCA state (Fig. 3.11).
#[pyclass(module = "dav._core")]
struct CcipcaCore {
    inner: Ccipca,
    scratch: Vec<f64>,
}

#[pymethods]
impl CcipcaCore {
    #[new]
    fn new(dim: usize, k: usize, n1: f64, n2: f64, b: f64, d: f64) -> PyResult<Self> {
        Ok(CcipcaCore {
            inner: Ccipca::try_new(dim, k, schedule(n1, n2, b, d)?).map_err(err)?,
            scratch: Vec::new(),
        })
    }

    /// Learns the rows of X (already validated by the Python layer).
    fn update_many(&mut self, py: Python<'_>, xs: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let dim = self.inner.dim;
        let data = matrix(&xs, dim, "X")?;
        let CcipcaCore { inner, scratch } = self;
        py.detach(|| {
            for row in data.chunks(dim) {
                inner.update(row, scratch);
            }
        });
        Ok(())
    }

    fn update_one(&mut self, x: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let x = slice1(&x, "x")?;
        if x.len() != self.inner.dim {
            return Err(PyValueError::new_err(format!(
                "x must have {} values, got {}",
                self.inner.dim,
                x.len()
            )));
        }
        self.inner.update(x, &mut self.scratch);
        Ok(())
    }

    #[getter]
    fn n(&self) -> u64 {
        self.inner.mean.n
    }

    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.mean.mean.to_pyarray(py)
    }

    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes =
            postcard::to_stdvec(&self.inner).map_err(|e| err(Error::Format(e.to_string())))?;
        Ok(PyBytes::new(py, &bytes))
    }

    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        let inner: Ccipca =
            postcard::from_bytes(data).map_err(|e| err(Error::Format(e.to_string())))?;
        inner.check().map_err(err)?;
        Ok(CcipcaCore {
            inner,
            scratch: Vec::new(),
        })
    }

    /// The unnormalised estimates v_i (k x dim), v_i -> lambda_i e_i.
    #[getter]
    fn vectors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.inner
            .v
            .to_pyarray(py)
            .reshape([self.inner.k, self.inner.dim])
    }
}

fn leaf_model_name(m: LeafModel) -> &'static str {
    match m {
        LeafModel::Lwr => "lwr",
        LeafModel::NearestNeighbour => "nn",
    }
}

/// `IhdrParams` from the defaults and the named values of `params`; an unknown name or a
/// value of the wrong type is a ValueError naming the parameter.
fn ihdr_params(params: Option<&Bound<'_, PyDict>>) -> PyResult<IhdrParams> {
    let mut p = IhdrParams::default();
    let Some(params) = params else {
        return Ok(p);
    };
    for (key, value) in params.iter() {
        let name: String = key.extract()?;
        let bad = |e: PyErr| PyValueError::new_err(format!("{name}: {e}"));
        match name.as_str() {
            "q" => p.q = value.extract().map_err(bad)?,
            "n_f" => p.n_f = value.extract().map_err(bad)?,
            "w_x" => p.w_x = value.extract().map_err(bad)?,
            "n_s" => p.n_s = value.extract().map_err(bad)?,
            "rho2" => p.rho2 = value.extract().map_err(bad)?,
            "new_cluster_distance" => p.new_cluster_distance = value.extract().map_err(bad)?,
            "vq_radius" => p.vq_radius = value.extract().map_err(bad)?,
            "replace_outputs" => p.replace_outputs = value.extract().map_err(bad)?,
            "relevance" => p.relevance = value.extract().map_err(bad)?,
            "denoise" => p.denoise = value.extract().map_err(bad)?,
            "n_q" => p.n_q = value.extract().map_err(bad)?,
            "lwr_neighbours" => p.lwr_neighbours = value.extract().map_err(bad)?,
            "h_t" => p.h_t = value.extract().map_err(bad)?,
            "ridge" => p.ridge = value.extract().map_err(bad)?,
            "leaf_model" => {
                p.leaf_model = match value.extract::<String>().map_err(bad)?.as_str() {
                    "lwr" => LeafModel::Lwr,
                    "nn" => LeafModel::NearestNeighbour,
                    other => {
                        return Err(PyValueError::new_err(format!(
                            "leaf_model must be 'lwr' or 'nn', got {other:?}"
                        )))
                    }
                }
            }
            "amnesic" => {
                let (n1, n2, b, d): (f64, f64, f64, f64) = value.extract().map_err(bad)?;
                p.amnesic = schedule(n1, n2, b, d)?;
            }
            other => {
                return Err(PyValueError::new_err(format!(
                    "unknown IHDR parameter {other:?}"
                )))
            }
        }
    }
    Ok(p)
}

/// An IHDR tree (appendix A).
#[pyclass(module = "dav._core")]
struct IhdrCore {
    tree: Tree,
}

#[pymethods]
impl IhdrCore {
    /// A tree for `dim_x` inputs and `dim_y` outputs; `params` names any of the fields of
    /// `IhdrParams` (the rest keep their defaults, `default_params()`).
    #[new]
    #[pyo3(signature = (dim_x, dim_y, params=None))]
    fn new(dim_x: usize, dim_y: usize, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(IhdrCore {
            tree: Tree::new(dim_x, dim_y, ihdr_params(params)?).map_err(err)?,
        })
    }

    /// Every parameter's default, by name (`amnesic` as (n1, n2, b, d)).
    #[staticmethod]
    fn default_params(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let p = IhdrParams::default();
        let d = PyDict::new(py);
        d.set_item("q", p.q)?;
        d.set_item("n_f", p.n_f)?;
        d.set_item("w_x", p.w_x)?;
        d.set_item("n_s", p.n_s)?;
        d.set_item("rho2", p.rho2)?;
        d.set_item("new_cluster_distance", p.new_cluster_distance)?;
        d.set_item("vq_radius", p.vq_radius)?;
        d.set_item("replace_outputs", p.replace_outputs)?;
        d.set_item("relevance", p.relevance)?;
        d.set_item("denoise", p.denoise)?;
        d.set_item("leaf_model", leaf_model_name(p.leaf_model))?;
        d.set_item("n_q", p.n_q)?;
        d.set_item("lwr_neighbours", p.lwr_neighbours)?;
        d.set_item("h_t", p.h_t)?;
        d.set_item("ridge", p.ridge)?;
        let a = p.amnesic;
        d.set_item("amnesic", (a.n1, a.n2, a.b, a.d))?;
        Ok(d)
    }

    fn add_patterns(
        &mut self,
        py: Python<'_>,
        xs: PyReadonlyArray2<'_, f64>,
        ys: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<()> {
        let (dx, dy) = (self.tree.dim_x, self.tree.dim_y);
        let (xs, ys) = (matrix(&xs, dx, "X")?, matrix(&ys, dy, "y")?);
        let tree = &mut self.tree;
        py.detach(|| tree.add_patterns(xs, ys)).map_err(err)
    }

    /// Predictions made for each row before it is learned (progressive validation).
    fn predict_then_learn<'py>(
        &mut self,
        py: Python<'py>,
        xs: PyReadonlyArray2<'py, f64>,
        ys: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (dx, dy) = (self.tree.dim_x, self.tree.dim_y);
        let (xs, ys) = (matrix(&xs, dx, "X")?, matrix(&ys, dy, "y")?);
        let n = ys.len() / dy;
        let mut out = vec![0.0; n * dy];
        let tree = &mut self.tree;
        py.detach(|| tree.predict_then_learn(xs, ys, &mut out))
            .map_err(err)?;
        out.to_pyarray(py).reshape([n, dy])
    }

    fn add_pattern(
        &mut self,
        x: PyReadonlyArray1<'_, f64>,
        y: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<()> {
        self.tree
            .add_pattern(slice1(&x, "x")?, slice1(&y, "y")?)
            .map_err(err)
    }

    fn predict_many<'py>(
        &self,
        py: Python<'py>,
        xs: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (dx, dy) = (self.tree.dim_x, self.tree.dim_y);
        let data = matrix(&xs, dx, "X")?;
        let n = data.len() / dx;
        let mut out = vec![0.0; n * dy];
        let tree = &self.tree;
        py.detach(|| {
            for (row, o) in data.chunks(dx).zip(out.chunks_mut(dy)) {
                tree.predict(row, o)?;
            }
            Ok(())
        })
        .map_err(err)?;
        out.to_pyarray(py).reshape([n, dy])
    }

    fn predict_one<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.tree.dim_y];
        self.tree.predict(slice1(&x, "x")?, &mut out).map_err(err)?;
        Ok(out.to_pyarray(py))
    }

    /// The k nearest prototypes of x's leaf: a list of (x, y, distance, count, id).
    #[allow(clippy::type_complexity)]
    fn retrieve<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
        k: usize,
    ) -> PyResult<
        Vec<(
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<f64>>,
            f64,
            u64,
            u64,
        )>,
    > {
        let primed = self.tree.retrieve(slice1(&x, "x")?, k).map_err(err)?;
        Ok(primed
            .into_iter()
            .map(|p| {
                (
                    p.x.to_pyarray(py),
                    p.y.to_pyarray(py),
                    p.distance,
                    p.count,
                    p.id,
                )
            })
            .collect())
    }

    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.tree.stats();
        let d = PyDict::new(py);
        d.set_item("depth", s.depth)?;
        d.set_item("nodes", s.nodes)?;
        d.set_item("leaves", s.leaves)?;
        d.set_item("prototypes", s.prototypes)?;
        d.set_item("samples", s.samples)?;
        d.set_item("bytes", s.bytes)?;
        Ok(d)
    }

    #[getter]
    fn dim_x(&self) -> usize {
        self.tree.dim_x
    }

    #[getter]
    fn dim_y(&self) -> usize {
        self.tree.dim_y
    }

    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.tree.to_bytes().map_err(err)?))
    }

    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(IhdrCore {
            tree: Tree::from_bytes(data).map_err(err)?,
        })
    }
}

/// Two arrays, one value per command.
type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// For each command (v[i], omega[i]) among the points (rows x, y; robot frame): the free time
/// and the least gap (at most `cap`) of driving it, given up below `floor[i]` if given
/// (dav_core::arcs).
#[pyfunction]
#[pyo3(signature = (points, v, omega, half_length, half_width, horizon, dt, start, limits, cap, floor=None))]
#[allow(clippy::too_many_arguments)]
fn arc_clearance<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    v: PyReadonlyArray1<'py, f64>,
    omega: PyReadonlyArray1<'py, f64>,
    half_length: f64,
    half_width: f64,
    horizon: f64,
    dt: f64,
    start: [f64; 2],
    limits: [f64; 2],
    cap: f64,
    floor: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Pair<'py>> {
    let check = ArcCheck {
        half_length,
        half_width,
        horizon,
        dt,
        start,
        limits,
        cap,
    };
    check.validate().map_err(err)?;
    let points = rows::<2>(&points, "points")?;
    let (v, omega) = (slice1(&v, "v")?, slice1(&omega, "omega")?);
    if v.len() != omega.len() {
        return Err(PyValueError::new_err(format!(
            "v and omega must have one length, got {} and {}",
            v.len(),
            omega.len()
        )));
    }
    let floor = floor.as_ref().map(|f| slice1(f, "floor")).transpose()?;
    if floor.is_some_and(|f| f.len() != v.len()) {
        return Err(PyValueError::new_err(format!(
            "floor must have one value a command ({}), got {}",
            v.len(),
            floor.map_or(0, <[f64]>::len)
        )));
    }
    let commands: Vec<[f64; 2]> = v.iter().zip(omega).map(|(&a, &b)| [a, b]).collect();
    let (free, least): (Vec<f64>, Vec<f64>) = check
        .clearances(&points, &commands, floor)
        .into_iter()
        .unzip();
    Ok((free.to_pyarray(py), least.to_pyarray(py)))
}

/// The scripted teacher's choice among arcs (`dav_core::teacher`), its settings fixed.
#[pyclass(module = "dav._core")]
struct TeacherCore {
    teacher: Teacher,
}

#[pymethods]
impl TeacherCore {
    /// `fan`: the arcs forward, rows (v, omega); `footprint`: half length and width;
    /// `limits`: (m/s^2, rad/s^2); `speeds`: (v_max, omega_max); `creep_margin`: None for
    /// the cycle's least clearance at every speed; `keep_turning`, `turn_left_first`: see
    /// `Teacher`.
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        fan: PyReadonlyArray2<'_, f64>,
        footprint: [f64; 2],
        horizon: f64,
        limits: [f64; 2],
        speeds: [f64; 2],
        look_ahead: f64,
        slow_clearance: f64,
        speed_step: f64,
        creep_margin: Option<f64>,
        turn_to_heading: bool,
        keep_turning: bool,
        turn_left_first: bool,
    ) -> PyResult<Self> {
        let check = ArcCheck {
            half_length: footprint[0],
            half_width: footprint[1],
            horizon,
            dt: 0.2,
            start: [0.0, 0.0],
            limits,
            cap: dav_core::teacher::CLEARANCE_CAP,
        };
        check.validate().map_err(err)?;
        for (name, v) in [
            ("v_max", speeds[0]),
            ("omega_max", speeds[1]),
            ("slow_clearance", slow_clearance),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "{name} must be > 0, got {v}"
                )));
            }
        }
        let fan = rows::<2>(&fan, "fan")?;
        if fan.is_empty() {
            return Err(PyValueError::new_err("the fan has no arc forward"));
        }
        Ok(TeacherCore {
            teacher: Teacher {
                check,
                fan,
                v_max: speeds[0],
                omega_max: speeds[1],
                look_ahead,
                slow_clearance,
                speed_step,
                creep_margin,
                turn_to_heading,
                keep_turning,
                turn_left_first,
            },
        })
    }

    /// The command (v, omega) for `points` to keep `least` clear of, the scan, `heading`
    /// and `velocity`, and whether `extra` (checked with the fan) is safe (None without).
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (points, ranges, bearings, heading, velocity, least, extra=None))]
    fn choose(
        &self,
        points: PyReadonlyArray2<'_, f64>,
        ranges: PyReadonlyArray1<'_, f64>,
        bearings: PyReadonlyArray1<'_, f64>,
        heading: f64,
        velocity: [f64; 2],
        least: f64,
        extra: Option<[f64; 2]>,
    ) -> PyResult<([f64; 2], Option<bool>)> {
        let points = rows::<2>(&points, "points")?;
        let (ranges, bearings) = (slice1(&ranges, "ranges")?, slice1(&bearings, "bearings")?);
        if ranges.len() != bearings.len() || ranges.is_empty() {
            return Err(PyValueError::new_err(format!(
                "ranges and bearings must have one length > 0, got {} and {}",
                ranges.len(),
                bearings.len()
            )));
        }
        let choice =
            (self.teacher).choose(&points, ranges, bearings, heading, velocity, least, extra);
        Ok((choice.action, choice.extra_safe))
    }
}

/// Wall and obstacle segments with a uniform-grid index (laser and collision queries).
#[pyclass(module = "dav._core")]
struct SegmentIndexCore {
    index: SegmentIndex,
}

fn rows<const N: usize>(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<[f64; N]>> {
    let shape = a.shape();
    if shape[1] != N {
        return Err(PyValueError::new_err(format!(
            "{what} must have {N} columns, got {}",
            shape[1]
        )));
    }
    Ok(slice2(a, what)?
        .chunks_exact(N)
        .map(|c| c.try_into().expect("N columns"))
        .collect())
}

#[pymethods]
impl SegmentIndexCore {
    #[new]
    fn new(segments: PyReadonlyArray2<'_, f64>, cell: f64) -> PyResult<Self> {
        Ok(SegmentIndexCore {
            index: SegmentIndex::new(rows::<4>(&segments, "segments")?, cell).map_err(err)?,
        })
    }

    /// Ranges from pose (x, y, yaw) at the bearings (robot frame), against the segments and
    /// the circles (rows cx, cy, r), clipped to max_range; `noise`, one value a bearing, is
    /// added to them before they are clipped to [0, max_range].
    #[pyo3(signature = (pose, bearings, max_range, circles, noise=None))]
    fn scan<'py>(
        &self,
        py: Python<'py>,
        pose: [f64; 3],
        bearings: PyReadonlyArray1<'py, f64>,
        max_range: f64,
        circles: PyReadonlyArray2<'py, f64>,
        noise: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let bearings = slice1(&bearings, "bearings")?;
        let circles = rows::<3>(&circles, "circles")?;
        let mut out = vec![0.0; bearings.len()];
        self.index
            .scan(pose, bearings, max_range, &circles, &mut out);
        if let Some(noise) = &noise {
            let noise = slice1(noise, "noise")?;
            if noise.len() != out.len() {
                return Err(PyValueError::new_err(format!(
                    "noise: {} values for {} bearings",
                    noise.len(),
                    out.len()
                )));
            }
            for (r, n) in out.iter_mut().zip(noise) {
                *r = (*r + n).clamp(0.0, max_range);
            }
        }
        Ok(out.to_pyarray(py))
    }

    /// Does the polygon (rows x, y) touch any segment?
    fn touches_polygon(&self, polygon: PyReadonlyArray2<'_, f64>) -> PyResult<bool> {
        Ok(self.index.touches_polygon(&rows::<2>(&polygon, "polygon")?))
    }

    /// Distance from (x, y) to the nearest segment, at most `radius`.
    fn clearance(&self, x: f64, y: f64, radius: f64) -> f64 {
        self.index.clearance(x, y, radius)
    }

    #[getter]
    fn n_segments(&self) -> usize {
        self.index.segments().len()
    }
}

/// The simulator's people (`dav_core::crowd`), stepped all at once.
#[pyclass(module = "dav._core")]
struct CrowdCore {
    crowd: Crowd,
}

#[pymethods]
impl CrowdCore {
    /// `points` (n, m, 2) and `cum` (n, m): the paths padded to m points; the rest one value
    /// a person.
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        points: PyReadonlyArray2<'_, f64>,
        cum: PyReadonlyArray2<'_, f64>,
        total: PyReadonlyArray1<'_, f64>,
        looped: Vec<bool>,
        speed: PyReadonlyArray1<'_, f64>,
        radius: PyReadonlyArray1<'_, f64>,
        sidestep: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Self> {
        let (n, m) = (cum.shape()[0], cum.shape()[1]);
        let points = rows::<2>(&points, "points")?;
        let cum = slice2(&cum, "cum")?;
        let columns = [
            ("total", slice1(&total, "total")?),
            ("speed", slice1(&speed, "speed")?),
            ("radius", slice1(&radius, "radius")?),
            ("sidestep", slice1(&sidestep, "sidestep")?),
        ];
        if points.len() != n * m {
            return Err(PyValueError::new_err(format!(
                "points: {} rows for {n} paths of {m} points",
                points.len()
            )));
        }
        let lengths = columns.iter().map(|(name, c)| (*name, c.len()));
        if let Some((name, len)) = lengths.chain([("looped", looped.len())]).find(|c| c.1 != n) {
            return Err(PyValueError::new_err(format!(
                "{name}: {len} values for {n} people"
            )));
        }
        let [total, speed, radius, sidestep] = columns.map(|c| c.1);
        let walkers: Vec<Walker> = (0..n)
            .map(|i| Walker {
                points: &points[i * m..(i + 1) * m],
                cum: &cum[i * m..(i + 1) * m],
                total: total[i],
                looped: looped[i],
                speed: speed[i],
                radius: radius[i],
                sidestep: sidestep[i],
            })
            .collect();
        Ok(CrowdCore {
            crowd: Crowd::new(&walkers).map_err(err)?,
        })
    }

    /// Everyone steps on for dt seconds, the robot's footprint of half sizes `half` at `pose`.
    fn step(
        &mut self,
        dt: f64,
        pose: [f64; 3],
        half: [f64; 2],
        walls: PyRef<'_, SegmentIndexCore>,
    ) {
        self.crowd.step(dt, pose, half, &walls.index);
    }

    /// The people as (cx, cy, r) rows.
    fn circles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let c = &self.crowd;
        let flat: Vec<f64> =
            c.xy.iter()
                .zip(c.radius())
                .flat_map(|(p, &r)| [p[0], p[1], r])
                .collect();
        flat.to_pyarray(py).reshape([c.len(), 3])
    }
}

/// The simulator's kinematic base (`dav_core::kinematic`).
#[pyclass(module = "dav._core")]
struct KinematicBaseCore {
    base: Base,
}

/// A step's (pose, velocity, phi, q_dot, estimate, odometry, collision).
type Stepped = (
    [f64; 3],
    [f64; 3],
    [f64; 4],
    [f64; 8],
    [f64; 3],
    [f64; 3],
    bool,
);

#[pymethods]
impl KinematicBaseCore {
    /// `half`: the footprint's half length and width; `accel`: the limits of (v_x, v_y,
    /// omega) per second; `casters`: (r, a, b).
    #[new]
    fn new(half: [f64; 2], accel: [f64; 3], casters: [f64; 3]) -> Self {
        let [r, a, b] = casters;
        KinematicBaseCore {
            base: Base {
                half,
                accel,
                casters: dav_core::body::base::Geometry { r, a, b },
            },
        }
    }

    /// Would the footprint at `pose` touch a wall or a person (rows cx, cy, r)?
    fn blocked(
        &self,
        walls: PyRef<'_, SegmentIndexCore>,
        people: PyReadonlyArray2<'_, f64>,
        pose: [f64; 3],
    ) -> PyResult<bool> {
        let people = rows::<3>(&people, "people")?;
        Ok(self.base.blocked(&walls.index, &people, pose))
    }

    /// One step of dt toward the body velocity `target`, then the encoders (plus `noise`)
    /// and dead reckoning from `odometry`.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        walls: PyRef<'_, SegmentIndexCore>,
        people: PyReadonlyArray2<'_, f64>,
        pose: [f64; 3],
        velocity: [f64; 3],
        phi: [f64; 4],
        odometry: [f64; 3],
        target: [f64; 3],
        dt: f64,
        noise: [f64; 8],
    ) -> PyResult<Stepped> {
        let people = rows::<3>(&people, "people")?;
        let mut m = Motion {
            pose,
            velocity,
            phi,
        };
        let collision = self.base.drive(&walls.index, &people, &mut m, target, dt);
        let q_dot = self.base.encoders(&m, &noise);
        let (estimate, odometry) = self.base.dead_reckon(&m.phi, &q_dot, odometry, dt);
        Ok((
            m.pose, m.velocity, m.phi, q_dot, estimate, odometry, collision,
        ))
    }

    /// (estimate, odometry): the body velocity of the joint rates `q_dot` at the steering
    /// angles `phi` (eq. 5.16) and the pose `odometry` moved on by it for dt.
    fn dead_reckon(
        &self,
        phi: [f64; 4],
        q_dot: [f64; 8],
        odometry: [f64; 3],
        dt: f64,
    ) -> ([f64; 3], [f64; 3]) {
        self.base.dead_reckon(&phi, &q_dot, odometry, dt)
    }
}

/// An occupancy grid with its cost-to-go toward a goal (thesis 5.3.3).
#[pyclass(module = "dav._core")]
struct GridPlannerCore {
    grid: Grid,
    ctg: Option<CostToGo>,
    goal: usize,
}

impl GridPlannerCore {
    fn cell(&self, row: usize, col: usize) -> PyResult<usize> {
        if row >= self.grid.ny || col >= self.grid.nx {
            return Err(PyValueError::new_err(format!(
                "cell ({row}, {col}) is outside the {} x {} grid",
                self.grid.ny, self.grid.nx
            )));
        }
        Ok(row * self.grid.nx + col)
    }

    fn ctg(&self) -> PyResult<&CostToGo> {
        self.ctg
            .as_ref()
            .ok_or_else(|| PyValueError::new_err("no plan yet: call plan(row, col) first"))
    }
}

#[pymethods]
impl GridPlannerCore {
    #[new]
    fn new(
        cell_cost: PyReadonlyArray2<'_, f64>,
        blocked: PyReadonlyArray2<'_, bool>,
        beta: f64,
        gamma: f64,
    ) -> PyResult<Self> {
        let shape = cell_cost.shape();
        if blocked.shape() != shape {
            return Err(PyValueError::new_err(format!(
                "costs {:?} and blocked {:?} differ in shape",
                shape,
                blocked.shape()
            )));
        }
        let blocked = flags(&blocked, "blocked")?;
        let grid = Grid::new(
            shape[1],
            shape[0],
            slice2(&cell_cost, "cell_cost")?.to_vec(),
            blocked,
            beta,
            gamma,
        )
        .map_err(err)?;
        Ok(GridPlannerCore {
            grid,
            ctg: None,
            goal: 0,
        })
    }

    /// Full-grid plan toward the goal cell.
    fn plan(&mut self, py: Python<'_>, row: usize, col: usize) -> PyResult<()> {
        let goal = self.cell(row, col)?;
        let grid = &self.grid;
        self.ctg = Some(py.detach(|| grid.plan(goal)).map_err(err)?);
        self.goal = goal;
        Ok(())
    }

    /// Marks cells blocked (e.g. obstacles just seen) and sets their costs; the plan is kept
    /// until `plan` or `replan` is called.
    fn update(
        &mut self,
        cell_cost: PyReadonlyArray2<'_, f64>,
        blocked: PyReadonlyArray2<'_, bool>,
    ) -> PyResult<()> {
        let shape = cell_cost.shape();
        if blocked.shape() != shape || [shape[0], shape[1]] != [self.grid.ny, self.grid.nx] {
            return Err(PyValueError::new_err("the grid's shape cannot change"));
        }
        let blocked = flags(&blocked, "blocked")?;
        let cost = slice2(&cell_cost, "cell_cost")?.to_vec();
        self.grid.update(cost, blocked).map_err(err)
    }

    /// Algorithm 1 inside the mask (the laser envelope).
    fn replan(&mut self, py: Python<'_>, inside: PyReadonlyArray2<'_, bool>) -> PyResult<()> {
        let inside = inside
            .as_slice()
            .map_err(|_| PyValueError::new_err("inside must be C-contiguous"))?;
        let (grid, goal) = (&self.grid, self.goal);
        let ctg = self
            .ctg
            .as_mut()
            .ok_or_else(|| PyValueError::new_err("plan before replanning"))?;
        py.detach(|| grid.replan(ctg, inside, goal)).map_err(err)
    }

    /// k(x) per cell (the best over directions when turning is charged), inf where unreachable.
    fn cost_to_go<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let ctg = self.ctg()?;
        let k: Vec<f64> = (0..self.grid.nx * self.grid.ny)
            .map(|c| ctg.k[ctg.best_state(c, None, self.grid.gamma)])
            .collect();
        k.to_pyarray(py).reshape([self.grid.ny, self.grid.nx])
    }

    /// Direction index (0 = E, counter-clockwise in 45 degree steps) of the next step from the
    /// cell for a robot facing direction `facing`, or -1 where the goal cannot be reached.
    #[pyo3(signature = (row, col, facing=None))]
    fn heading(&self, row: usize, col: usize, facing: Option<usize>) -> PyResult<i8> {
        let cell = self.cell(row, col)?;
        let ctg = self.ctg()?;
        let s = ctg.best_state(cell, facing.map(|f| f % 8), self.grid.gamma);
        Ok(if ctg.k[s].is_finite() {
            ctg.next[s]
        } else {
            -1
        })
    }

    /// The planned path's cells (row, col) from a start cell.
    #[pyo3(signature = (row, col, facing=None, max_len=100000))]
    fn path(
        &self,
        row: usize,
        col: usize,
        facing: Option<usize>,
        max_len: usize,
    ) -> PyResult<Vec<(usize, usize)>> {
        let cell = self.cell(row, col)?;
        let nx = self.grid.nx;
        Ok(self
            .ctg()?
            .path(&self.grid, cell, facing.map(|f| f % 8), max_len)
            .into_iter()
            .map(|c| (c / nx, c % nx))
            .collect())
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(amnesic_weights, m)?)?;
    m.add_function(wrap_pyfunction!(arc_clearance, m)?)?;
    m.add_function(wrap_pyfunction!(build_info, m)?)?;
    m.add_class::<AmnesicStats>()?;
    m.add_class::<CcipcaCore>()?;
    m.add_class::<IhdrCore>()?;
    m.add("IHDR_FORMAT_VERSION", dav_core::ihdr::FORMAT_VERSION)?;
    m.add_class::<SegmentIndexCore>()?;
    m.add_class::<CrowdCore>()?;
    m.add_class::<KinematicBaseCore>()?;
    m.add_class::<GridPlannerCore>()?;
    m.add_class::<TeacherCore>()?;
    m.add("TEACHER_CLEARANCE_CAP", dav_core::teacher::CLEARANCE_CAP)?;
    body::register(m)?;
    Ok(())
}
