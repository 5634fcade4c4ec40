//! # skidpad
//!
//! A simulator and test bench for differential-drive robots that slip and
//! skid. It closes the loop of Lin, Xu & Zheng, *Predefined Time Active
//! Disturbance Rejection for Nonholonomic Mobile Robots* (Mathematics 2023,
//! 11(12), 2704) on two plants: the paper's kinematic model and a rapier3d
//! rigid-body robot whose slip comes from wheel–ground friction.
//!
//! Architecture, in the order a step runs (see [`sim`]):
//! sense ([`plant`]) → estimate ([`observer`]) → reference ([`reference`]) →
//! control ([`controller`]) → actuate → plant step → record ([`output`]).
//! World files ([`world`]) are parsed raw, validated once and resolved into the
//! types these modules run on.

pub mod compare;
pub mod controller;
pub mod disturbance;
pub mod math;
pub mod observer;
pub mod output;
pub mod plant;
pub mod reference;
pub mod rng;
pub mod signal;
pub mod sim;
pub mod sweep;
pub mod world;
