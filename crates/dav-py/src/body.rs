//! Bindings of dav_core::body: the D-H trees of the arms, torso and neck, and the caster base.

use crate::{err, rows, slice1};
use dav_core::body::base::{Circle, Geometry, Inertia, Loop, Model, Plant, State};
use dav_core::body::spatial::Pose;
use dav_core::body::tree::{Frames, Link, Tree};
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, ToPyArray,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Two arrays of one kind.
type Pair<'py, T> = (Bound<'py, T>, Bound<'py, T>);

/// A tree of revolute D-H joints with inertias (see dav_core::body::tree).
#[pyclass(module = "dav._core")]
pub struct BodyTreeCore {
    tree: Tree,
}

fn matrices<'py>(py: Python<'py>, poses: &[Pose]) -> Bound<'py, PyArray3<f64>> {
    let mut out = vec![0.0; 16 * poses.len()];
    for (pose, chunk) in poses.iter().zip(out.chunks_exact_mut(16)) {
        pose.write_matrix(chunk);
    }
    out.to_pyarray(py)
        .reshape([poses.len(), 4, 4])
        .expect("16 values a pose")
}

fn square<'py>(py: Python<'py>, values: Vec<f64>, n: usize) -> Bound<'py, PyArray2<f64>> {
    values.to_pyarray(py).reshape([n, n]).expect("n x n values")
}

impl BodyTreeCore {
    fn frames_at(&self, q: &PyReadonlyArray1<'_, f64>) -> PyResult<Frames> {
        self.tree.frames(slice1(q, "q")?).map_err(err)
    }

    fn link_index(&self, end: usize) -> PyResult<usize> {
        if end >= self.tree.n() {
            return Err(PyValueError::new_err(format!(
                "link {end} is not in a tree of {} links",
                self.tree.n()
            )));
        }
        Ok(end)
    }
}

#[pymethods]
impl BodyTreeCore {
    /// parents (-1: on the root), mounts (n, 16: row-major 4 x 4), dh (n, 3: a, alpha, d),
    /// mass (n), com (n, 3), inertia (n, 9: row-major 3 x 3), gravity (3).
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        parents: Vec<i64>,
        mounts: PyReadonlyArray2<'_, f64>,
        dh: PyReadonlyArray2<'_, f64>,
        mass: PyReadonlyArray1<'_, f64>,
        com: PyReadonlyArray2<'_, f64>,
        inertia: PyReadonlyArray2<'_, f64>,
        gravity: [f64; 3],
    ) -> PyResult<Self> {
        let n = parents.len();
        let mounts = rows::<16>(&mounts, "mounts")?;
        let dh = rows::<3>(&dh, "dh")?;
        let mass = slice1(&mass, "mass")?;
        let com = rows::<3>(&com, "com")?;
        let inertia = rows::<9>(&inertia, "inertia")?;
        if [mounts.len(), dh.len(), mass.len(), com.len(), inertia.len()]
            .iter()
            .any(|&k| k != n)
        {
            return Err(PyValueError::new_err(format!(
                "every link needs a parent, mount, D-H row, mass, centre and inertia ({n} parents)"
            )));
        }
        let links = (0..n)
            .map(|i| Link {
                parent: usize::try_from(parents[i]).ok(),
                mount: Pose::from_matrix(&mounts[i]),
                a: dh[i][0],
                alpha: dh[i][1],
                d: dh[i][2],
                mass: mass[i],
                com: com[i],
                inertia: [
                    [inertia[i][0], inertia[i][1], inertia[i][2]],
                    [inertia[i][3], inertia[i][4], inertia[i][5]],
                    [inertia[i][6], inertia[i][7], inertia[i][8]],
                ],
            })
            .collect();
        Ok(BodyTreeCore {
            tree: Tree::new(links, gravity).map_err(err)?,
        })
    }

    #[getter]
    fn n(&self) -> usize {
        self.tree.n()
    }

    /// (axis frames, link frames), each (n, 4, 4), in the root frame.
    fn frames<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Pair<'py, PyArray3<f64>>> {
        let f = self.frames_at(&q)?;
        Ok((matrices(py, &f.axis), matrices(py, &f.link)))
    }

    /// (link `end`'s frame 4 x 4, the geometric Jacobian 6 x n of its origin), in one pass.
    fn fkine_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        end: usize,
    ) -> PyResult<Pair<'py, PyArray2<f64>>> {
        let end = self.link_index(end)?;
        let f = self.frames_at(&q)?;
        let n = self.tree.n();
        let mut jac = vec![0.0; 6 * n];
        self.tree.jacobian(&f, end, f.link[end].p, &mut jac);
        let mut pose = vec![0.0; 16];
        f.link[end].write_matrix(&mut pose);
        Ok((
            square(py, pose, 4),
            jac.to_pyarray(py).reshape([6, n]).expect("6 x n"),
        ))
    }

    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.tree.n();
        let mut out = vec![0.0; n * n];
        self.tree
            .mass_matrix(slice1(&q, "q")?, &mut out)
            .map_err(err)?;
        Ok(square(py, out, n))
    }

    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        qd: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.tree.n();
        let mut out = vec![0.0; n * n];
        self.tree
            .coriolis(slice1(&q, "q")?, slice1(&qd, "qd")?, &mut out)
            .map_err(err)?;
        Ok(square(py, out, n))
    }

    fn gravity_torques<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.tree.n()];
        self.tree
            .gravity_torques(slice1(&q, "q")?, &mut out)
            .map_err(err)?;
        Ok(out.to_pyarray(py))
    }

    /// (D, C, g) at (q, q') in one call.
    #[allow(clippy::type_complexity)]
    fn terms<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        qd: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let n = self.tree.n();
        let (mut d, mut c, mut g) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n]);
        self.tree
            .terms(slice1(&q, "q")?, slice1(&qd, "qd")?, &mut d, &mut c, &mut g)
            .map_err(err)?;
        Ok((square(py, d, n), square(py, c, n), g.to_pyarray(py)))
    }

    /// tau by recursive Newton-Euler.
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        qd: PyReadonlyArray1<'py, f64>,
        qdd: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.tree.n()];
        self.tree
            .inverse_dynamics(
                slice1(&q, "q")?,
                slice1(&qd, "qd")?,
                slice1(&qdd, "qdd")?,
                &mut out,
            )
            .map_err(err)?;
        Ok(out.to_pyarray(py))
    }
}

fn model(geometry: [f64; 3], inertia: [f64; 4]) -> Model {
    Model {
        geometry: self::geometry(geometry),
        inertia: Inertia {
            m: inertia[0],
            inertia: inertia[1],
            i_s: inertia[2],
            i_w: inertia[3],
        },
    }
}

fn geometry(g: [f64; 3]) -> Geometry {
    Geometry {
        r: g[0],
        a: g[1],
        b: g[2],
    }
}

/// B(phi), 8 x 3, for the geometry (r, a, b).
#[pyfunction]
fn base_jacobian<'py>(py: Python<'py>, g: [f64; 3], phi: [f64; 4]) -> Bound<'py, PyArray2<f64>> {
    let b = geometry(g).jacobian(&phi);
    b.concat().to_pyarray(py).reshape([8, 3]).expect("8 x 3")
}

/// B' v along the motion (8).
#[pyfunction]
fn base_jacobian_rate(g: [f64; 3], phi: [f64; 4], v: [f64; 3]) -> [f64; 8] {
    geometry(g).jacobian_rate(&phi, v)
}

/// The least-squares body velocity from joint rates.
#[pyfunction]
fn base_body_velocity(g: [f64; 3], phi: [f64; 4], q_dot: [f64; 8]) -> [f64; 3] {
    geometry(g).body_velocity(&phi, &q_dot)
}

/// The steering angles after dt at body velocity v.
#[pyfunction]
fn base_steer(g: [f64; 3], phi: [f64; 4], v: [f64; 3], dt: f64) -> [f64; 4] {
    geometry(g).steer(&phi, v, dt)
}

/// (B^T J0 B + M0, B^T J0 B' v + c(v)) for the geometry and inertias (m, I, I_s, I_w).
#[pyfunction]
fn base_mass_bias(
    g: [f64; 3],
    inertia: [f64; 4],
    phi: [f64; 4],
    v: [f64; 3],
) -> ([[f64; 3]; 3], [f64; 3]) {
    let m = model(g, inertia);
    (m.mass(&phi), m.bias(&phi, v))
}

/// The torques of the inner loop (eqs. 2.55, 2.57, 2.58).
#[pyfunction]
#[pyo3(signature = (g, inertia, k_perp, phi, v, u, q_dot=None))]
fn base_torques(
    g: [f64; 3],
    inertia: [f64; 4],
    k_perp: f64,
    phi: [f64; 4],
    v: [f64; 3],
    u: [f64; 3],
    q_dot: Option<[f64; 8]>,
) -> [f64; 8] {
    model(g, inertia).torques(k_perp, &phi, v, u, q_dot.as_ref())
}

fn circle(c: [f64; 8]) -> Circle {
    Circle {
        centre: [c[0], c[1]],
        radius: c[2],
        speed: c[3],
        w_radius: c[4],
        w_speed: c[5],
        w_turn: c[6],
        start_speed: c[7],
    }
}

/// The circle's world acceleration (a_x, a_y, omega') at a pose and world velocity.
#[pyfunction]
fn circle_acceleration(c: [f64; 8], pose: [f64; 3], v_world: [f64; 2], omega: f64) -> [f64; 3] {
    circle(c).acceleration(pose, v_world, omega)
}

fn plant(c: Option<f64>) -> PyResult<Plant> {
    match c {
        None => Ok(Plant::Rigid),
        Some(c) if c.is_finite() && c > 0.0 => Ok(Plant::Compliant { c }),
        Some(c) => Err(PyValueError::new_err(format!(
            "a tyre's damping must be a positive number of N s/m, got {c}"
        ))),
    }
}

/// The closed loop of Fig. 2.15 following a circle; returns the logs as arrays.
#[pyfunction]
#[pyo3(signature = (plant_geometry, plant_inertia, tyre, controller_geometry, controller_inertia,
                    k_perp, path, pose, phi, steps, period, substeps, noise))]
#[allow(clippy::too_many_arguments)]
fn base_follow<'py>(
    py: Python<'py>,
    plant_geometry: [f64; 3],
    plant_inertia: [f64; 4],
    tyre: Option<f64>,
    controller_geometry: [f64; 3],
    controller_inertia: [f64; 4],
    k_perp: f64,
    path: [f64; 8],
    pose: [f64; 3],
    phi: [f64; 4],
    steps: usize,
    period: f64,
    substeps: usize,
    noise: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    if period.is_nan() || period <= 0.0 || substeps == 0 {
        return Err(PyValueError::new_err(
            "the period must be positive and the substeps at least 1",
        ));
    }
    let noise = rows::<8>(&noise, "noise")?;
    let looped = Loop {
        controller: model(controller_geometry, controller_inertia),
        k_perp,
        period,
        substeps,
    };
    let plant_model = model(plant_geometry, plant_inertia);
    let (plant, path) = (plant(tyre)?, circle(path));
    let start = State::at_rest(pose, phi);
    let log = py.detach(|| looped.follow(&plant_model, plant, &path, start, steps, &noise));
    let out = PyDict::new(py);
    let k = log.pose.len();
    out.set_item("pose", log.pose.concat().to_pyarray(py).reshape([k, 3])?)?;
    out.set_item(
        "estimate",
        log.estimate.concat().to_pyarray(py).reshape([k, 3])?,
    )?;
    out.set_item("v", log.v.concat().to_pyarray(py).reshape([k, 3])?)?;
    out.set_item("phi", log.phi.concat().to_pyarray(py).reshape([k, 4])?)?;
    out.set_item("q_dot", log.q_dot.concat().to_pyarray(py).reshape([k, 8])?)?;
    Ok(out)
}

/// The base's (pose, v, phi, q_dot).
type BaseState = ([f64; 3], [f64; 3], [f64; 4], [f64; 8]);

/// Drive the base toward a body velocity for `periods` of `period` s (see Loop::track); the
/// state is (pose, v, phi, q_dot) and comes back advanced.
#[pyfunction]
#[pyo3(signature = (geometry, inertia, tyre, k_perp, state, target, gain, max_accel, periods,
                    period=0.01, substeps=20))]
#[allow(clippy::too_many_arguments)]
fn base_track(
    geometry: [f64; 3],
    inertia: [f64; 4],
    tyre: Option<f64>,
    k_perp: f64,
    state: BaseState,
    target: [f64; 3],
    gain: f64,
    max_accel: [f64; 3],
    periods: usize,
    period: f64,
    substeps: usize,
) -> PyResult<BaseState> {
    let m = model(geometry, inertia);
    let looped = Loop {
        controller: m,
        k_perp,
        period,
        substeps: substeps.max(1),
    };
    let (pose, v, phi, q_dot) = state;
    let mut s = State {
        pose,
        v,
        phi,
        q_dot,
    };
    looped.track(&m, plant(tyre)?, &mut s, target, gain, max_accel, periods);
    Ok((s.pose, s.v, s.phi, s.q_dot))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<BodyTreeCore>()?;
    m.add_function(wrap_pyfunction!(base_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(base_jacobian_rate, m)?)?;
    m.add_function(wrap_pyfunction!(base_body_velocity, m)?)?;
    m.add_function(wrap_pyfunction!(base_steer, m)?)?;
    m.add_function(wrap_pyfunction!(base_mass_bias, m)?)?;
    m.add_function(wrap_pyfunction!(base_torques, m)?)?;
    m.add_function(wrap_pyfunction!(circle_acceleration, m)?)?;
    m.add_function(wrap_pyfunction!(base_follow, m)?)?;
    m.add_function(wrap_pyfunction!(base_track, m)?)?;
    Ok(())
}
