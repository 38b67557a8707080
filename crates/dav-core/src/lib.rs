//! dav-core: the numerical kernels of Dav, free of any Python.
//!
//! * [`amnesic`]: the amnesic averages of thesis eqs. 3.11-3.13.
//! * [`arcs`]: the clearance of driving arcs among laser points (the teacher's check).
//! * [`body`]: kinematics and dynamics of the body and the base (thesis chapter 2).
//! * [`ccipca`]: candid covariance-free incremental PCA (thesis 3.5.2).
//! * [`crowd`]: people walking their paths, yielding to the robot (the simulator's crowd).
//! * [`geometry`]: segment index, laser ray casting, footprint collision (the world).
//! * [`kinematic`]: the simulator's kinematic base (one control step among walls and people).
//! * [`planner`]: grid planning with local re-planning (thesis 5.3.3-5.3.4).
//! * [`teacher`]: the scripted teacher's choice among arcs (thesis 5.4, 5.6).
//! * [`ihdr`]: incremental hierarchical discriminant regression (thesis 3.5.3, appendix A).

pub mod amnesic;
pub mod arcs;
pub mod body;
pub mod ccipca;
pub mod crowd;
pub mod geometry;
pub mod ihdr;
pub mod kinematic;
pub mod linalg;
pub mod planner;
pub mod teacher;

/// Every failure a caller can cause; the bindings turn each into a Python `ValueError`.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
    #[error("wrong shape: {0}")]
    Shape(String),
    #[error("not a finite number: {0}")]
    NonFinite(String),
    #[error("unreadable data: {0}")]
    Format(String),
}
