//! Dav's body (thesis chapter 2): trees of D-H joints and their dynamics, and the four-caster
//! base with its feedback-linearising controller.

pub mod base;
pub mod spatial;
pub mod tree;
