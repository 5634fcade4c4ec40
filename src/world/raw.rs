//! The world file as written: every field optional (defaults are documented
//! here and applied by [`super::validate`]), unknown fields refused.
//! Units are SI; angles are radians.

use schemars::JsonSchema;
use serde::Deserialize;

use super::WorldError;

/// Parses JSON text into the raw world, naming the field path on error.
pub fn parse(text: &str, origin: &str) -> Result<RawWorld, WorldError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        WorldError::Parse {
            origin: origin.to_string(),
            path,
            message: e.into_inner().to_string(),
        }
    })
}

/// A skidpad world: one closed-loop scenario.
#[derive(Debug, Clone, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawWorld {
    /// JSON Schema reference for editors; ignored.
    #[serde(rename = "$schema")]
    pub schema: Option<String>,
    /// Name shown in tables. Default: the file stem.
    pub name: Option<String>,
    /// Free text.
    pub description: Option<String>,
    /// Seed of every random draw in the run (noise signals, sensor noise). Default 0.
    pub seed: Option<u64>,
    /// Simulated time, s. Default 12.
    pub duration: Option<f64>,
    /// Plant step, s. Default 0.001 (the paper's step).
    pub dt: Option<f64>,
    /// Control period as a multiple of `dt` (integer ≥ 1). Default 1.
    pub control_every: Option<u32>,
    /// Record one trace row every this many plant steps (integer ≥ 1). Default 1.
    pub record_every: Option<u32>,
    /// The tracked point and the start pose.
    pub robot: Option<RawRobot>,
    /// The reference trajectory. Default: the circle of Erratum E1 with `v_d = 5`, `w_d = 1`.
    pub reference: Option<RawReference>,
    /// The plant. Default: kinematic with the paper's disturbances.
    pub plant: Option<RawPlant>,
    /// The disturbance observer. Default: predefined-time with MATH.md §10's gains.
    pub observer: Option<RawObserver>,
    /// The controller. Default: the paper's with `T_c03 = 1, T_c04 = 2, T_c05 = 3`.
    pub controller: Option<RawController>,
    /// Tolerances used to score the run.
    pub metrics: Option<RawMetrics>,
}

/// Geometry of the tracked point and the start pose.
#[derive(Debug, Clone, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRobot {
    /// Offset `d` of the tracked point P ahead of the wheel-axle centre, m. Default 0.1 (MATH.md §10).
    pub d: Option<f64>,
    /// Start pose of P. Default `(1, −1, 0.5)` (MATH.md §10).
    pub start: Option<RawPose>,
}

/// A planar pose.
#[derive(Debug, Clone, Copy, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawPose {
    /// m. Default 0.
    pub x: Option<f64>,
    /// m. Default 0.
    pub y: Option<f64>,
    /// Heading, rad, counter-clockwise from +x. Default 0.
    pub theta: Option<f64>,
}

/// A reference trajectory satisfying eq. (7).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawReference {
    /// The circle of Erratum E1: radius `v_d / w_d`, starting at `start` heading along it;
    /// `w_d < 0` turns clockwise.
    Circle {
        /// Forward speed, m/s (> 0). Default 5.
        v_d: Option<f64>,
        /// Yaw rate, rad/s (≠ 0). Default 1.
        w_d: Option<f64>,
        /// Start pose of the reference. Default the origin heading +x.
        start: Option<RawPose>,
    },
    /// A reference integrated from time profiles `v_d(t)` and `w_d(t)`.
    Profile {
        /// Forward speed profile, m/s.
        v_d: RawSignal,
        /// Yaw-rate profile, rad/s.
        w_d: RawSignal,
        /// Start pose. Default the origin heading +x.
        start: Option<RawPose>,
    },
}

/// A scalar signal of time `t` (s).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawSignal {
    /// A constant.
    Constant {
        /// The value.
        value: f64,
    },
    /// `offset + amplitude sin(omega t + phase)`.
    Sine {
        /// Amplitude (≥ 0).
        amplitude: f64,
        /// Angular frequency, rad/s (≥ 0).
        omega: f64,
        /// Phase, rad. Default 0.
        phase: Option<f64>,
        /// Offset. Default 0.
        offset: Option<f64>,
    },
    /// `offset + amplitude cos(omega t + phase)`.
    Cosine {
        /// Amplitude (≥ 0).
        amplitude: f64,
        /// Angular frequency, rad/s (≥ 0).
        omega: f64,
        /// Phase, rad. Default 0.
        phase: Option<f64>,
        /// Offset. Default 0.
        offset: Option<f64>,
    },
    /// `before` until `time`, `after` from then on.
    Step {
        /// Switching time, s (≥ 0).
        time: f64,
        /// Value before. Default 0.
        before: Option<f64>,
        /// Value after.
        after: f64,
    },
    /// `from` until `start`, linear to `to` at `end`, then `to`.
    Ramp {
        /// Ramp start, s (≥ 0).
        start: f64,
        /// Ramp end, s (> start).
        end: f64,
        /// Value before. Default 0.
        from: Option<f64>,
        /// Value after.
        to: f64,
    },
    /// Sum of signals.
    Sum {
        /// The terms (at least one).
        terms: Vec<RawSignal>,
    },
    /// Bounded seeded noise: 8 sinusoids with frequencies in `[bandwidth/10, bandwidth]`;
    /// `|value| ≤ amplitude`, `|rate| ≤ amplitude · bandwidth`.
    Noise {
        /// Bound of the value (≥ 0).
        amplitude: f64,
        /// Highest angular frequency, rad/s (> 0).
        bandwidth: f64,
        /// Seed. Default: derived from the world's `seed` and the signal's place.
        seed: Option<u64>,
    },
}

/// The plant.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawPlant {
    /// The paper's kinematic model, eq. (6), with disturbances as signals.
    /// Defaults are the paper's Section 4: `η_v = 0.4 cos 10t`, `η_w = 0.7 sin t`, `μ = 2`.
    Kinematic {
        /// Longitudinal slip `η_v(t)`, m/s.
        eta_v: Option<RawSignal>,
        /// Yaw-rate slip `η_w(t)`, rad/s.
        eta_w: Option<RawSignal>,
        /// Lateral skid `μ(t)`, m/s.
        mu: Option<RawSignal>,
    },
}

/// Discretisation of the predefined-time terms over a control period.
#[derive(Debug, Clone, Copy, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RawDiscretization {
    /// Implicit Euler: stable for any argument, no chattering (default).
    Implicit,
    /// Explicit Euler of the continuous law.
    Explicit,
}

/// The disturbance observer.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawObserver {
    /// The predefined-time observers of Lemmas 3–5 (MATH.md §6).
    PredefinedTime {
        /// `k01 > 0`. Default 5.
        k01: Option<f64>,
        /// `k02 > 0`. Default 2.
        k02: Option<f64>,
        /// `p > 1`. Default 2.
        p: Option<f64>,
        /// `k03 > 0`, 1/s. Default 20.
        k03: Option<f64>,
        /// Predefined time of the η_w observer, s. Default 0.1.
        t_c01: Option<f64>,
        /// Predefined time of the μ and η_v observers, s. Default 0.1.
        t_c02: Option<f64>,
        /// Bound of `|η_v|`, m/s. Default 0.4.
        eps01: Option<f64>,
        /// Bound of `|η̇_v|`, m/s². Default 0.4.
        eps11: Option<f64>,
        /// Bound of `|η_w|`, rad/s. Default 0.7.
        eps02: Option<f64>,
        /// Bound of `|η̇_w|`, rad/s². Default 0.7.
        eps12: Option<f64>,
        /// Bound of `|μ|`, m/s. Default 2.
        eps03: Option<f64>,
        /// Bound of `|μ̇|`, m/s². Default 2.
        eps13: Option<f64>,
        /// Default `implicit`.
        discretization: Option<RawDiscretization>,
    },
    /// Linear ESO per channel, pose-only (MATH.md §9).
    Eso {
        /// Bandwidth `ω_o`, rad/s (> 0). Default 40.
        omega_o: Option<f64>,
    },
    /// The true disturbances (an upper bound of what estimation buys).
    Oracle {},
}

/// The controller.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawController {
    /// The paper's controller, Theorems 1–3 (MATH.md §7).
    Paper {
        /// `k01 > 0`. Default 5.
        k01: Option<f64>,
        /// `k02 > 0`. Default 2.
        k02: Option<f64>,
        /// `p > 1`. Default 2.
        p: Option<f64>,
        /// Predefined time of θ_e, s. Default 1.
        t_c03: Option<f64>,
        /// Predefined time of y_e, s. Default 2.
        t_c04: Option<f64>,
        /// Predefined time of s = x_e − x_e*, s. Default 3.
        t_c05: Option<f64>,
        /// Smallest `|w_d|` accepted on the horizon, rad/s (> 0). Default 0.05.
        w_min: Option<f64>,
        /// Keep the `μ̂̇` term of eq. (33). Default true.
        mu_hat_dot: Option<bool>,
        /// Track the Section 3.3 shifted point (MATH.md §8, E7). Default false.
        redesign: Option<bool>,
        /// Default `implicit`.
        discretization: Option<RawDiscretization>,
    },
    /// The point-tracking law (MATH.md §8); needs `robot.d > 0`.
    Point {
        /// `k01 > 0`. Default 5.
        k01: Option<f64>,
        /// `k02 > 0`. Default 2.
        k02: Option<f64>,
        /// `p > 1`. Default 2.
        p: Option<f64>,
        /// Predefined time of each position axis, s. Default 1.
        t_c: Option<f64>,
        /// Default `implicit`.
        discretization: Option<RawDiscretization>,
    },
    /// Kanayama et al. (1990), without disturbance compensation.
    Kanayama {
        /// `k_x`, 1/s (≥ 0). Default 2.
        k_x: Option<f64>,
        /// `k_y`, 1/m² (≥ 0). Default 0.2.
        k_y: Option<f64>,
        /// `k_θ`, 1/m (≥ 0). Default 0.8.
        k_theta: Option<f64>,
    },
}

/// Tolerances that score a run (settling, pass/fail flags).
#[derive(Debug, Clone, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawMetrics {
    /// Tolerance on `x_e` around its expected steady value, m. Default 0.15.
    pub tol_x_e: Option<f64>,
    /// Tolerance on `y_e`, m. Default 0.05.
    pub tol_y_e: Option<f64>,
    /// Tolerance on `θ_e`, rad. Default 0.01.
    pub tol_theta_e: Option<f64>,
    /// Tolerance on each estimation error (unit of the disturbance). Default 0.05.
    /// It also sets the ball radius `ϵ` of the bounds T01, T02 (MATH.md §6).
    pub tol_estimate: Option<f64>,
    /// Start of the steady-state tail, s. Default: the controller's bound (T05 for the
    /// paper's, T02 + T_c for the point law), else half the duration.
    pub tail_start: Option<f64>,
}
