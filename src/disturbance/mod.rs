//! The disturbance-injection layer: one `disturbances` list in the world file,
//! applied by the runner to either plant where it has a meaning (validation
//! refuses it where it has none). Four places in the loop:
//!
//! - **traction and forces** ([`Injector::before_step`], every plant step,
//!   rapier only): friction scale schedules per wheel, random telegraph
//!   friction, patches that appear or move, forces (wind, slope change,
//!   pulses) and impulses on the chassis in the world or body frame;
//! - **actuators** ([`Injector::actuate`], both plants for command faults;
//!   wheel speed faults, torque-limit drops and dead wheels on rapier): the
//!   observers see the command the controller sent, the plant gets the faulty one;
//! - **sensors** ([`Injector::sense`], both plants, at each control instant):
//!   seeded Gaussian noise on pose and rates, bias, a latency of `k` control
//!   periods, dropouts (the last reading is held);
//! - **record**: every disturbance writes its own trace columns, prefixed
//!   `d<index>_`, so an effect can be traced to its cause.
//!
//! The kinematic plant's analytic `η_v, η_w, μ` stay in `plant` (they are its
//! traction model); sensor and command faults apply to it as to rapier.

use std::collections::VecDeque;

use serde::Serialize;

use crate::math::to_world;
use crate::plant::rapier::Patch;
use crate::plant::{Command, Measurement, Plant};
use crate::rng::Rng;
use crate::signal::Signal;

/// Which wheel a disturbance acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Wheel {
    /// The left wheel (+y side of the body).
    Left,
    /// The right wheel.
    Right,
    /// Both wheels.
    Both,
}

impl Wheel {
    fn mask(self) -> [bool; 2] {
        match self {
            Wheel::Left => [true, false],
            Wheel::Right => [false, true],
            Wheel::Both => [true, true],
        }
    }
}

/// Frame a force or impulse is given in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Frame {
    /// World x east, y north.
    World,
    /// Body x forward, y left (turns with the robot).
    Body,
}

/// A time window `[from, until)`, s.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Window {
    /// Start, s.
    pub from: f64,
    /// End (exclusive), s; `f64::INFINITY` for never.
    pub until: f64,
}

impl Window {
    /// Whether `t` lies in the window.
    #[inline]
    pub fn contains(&self, t: f64) -> bool {
        t >= self.from && t < self.until
    }
}

/// One resolved disturbance.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Disturbance {
    /// Friction multiplied by `scale(t)` (dimensionless, ≥ 0) on a wheel. Rapier.
    FrictionScale {
        /// Wheel.
        wheel: Wheel,
        /// Scale schedule (step, ramp, sine, … of [`Signal`]).
        scale: Signal,
    },
    /// Friction scale switching between `low` and `high` at random times
    /// (a Poisson process of `rate` switches per second, seeded). Rapier.
    FrictionTelegraph {
        /// Wheel.
        wheel: Wheel,
        /// Scale in the low state.
        low: f64,
        /// Scale in the high state (the state at t = 0).
        high: f64,
        /// Mean switches per second.
        rate: f64,
        /// Seed of the switching times.
        seed: u64,
        /// Switching times, s (drawn at validation for the whole horizon).
        #[serde(skip)]
        switches: Vec<f64>,
    },
    /// A friction patch present during `window`, moving at `velocity` from its
    /// place at `window.from`. Rapier.
    Patch {
        /// The patch at `window.from`.
        patch: Patch,
        /// When it exists.
        window: Window,
        /// Velocity of the patch, m/s, world frame.
        velocity: [f64; 2],
    },
    /// A force on the chassis centre of mass, N (constant wind, a slope change,
    /// pulses as step sums). Rapier.
    Force {
        /// Frame of `fx, fy`.
        frame: Frame,
        /// x component, N.
        fx: Signal,
        /// y component, N.
        fy: Signal,
    },
    /// An impulse on the chassis centre of mass at `time`, N·s. Rapier.
    Impulse {
        /// When, s.
        time: f64,
        /// Frame of `px, py`.
        frame: Frame,
        /// x component, N·s.
        px: f64,
        /// y component, N·s.
        py: f64,
    },
    /// The plant receives `(v_gain v + v_offset, w_gain w + w_offset)` during
    /// `window`. Both plants.
    CommandFault {
        /// When.
        window: Window,
        /// Gain on v.
        v_gain: f64,
        /// Offset on v, m/s.
        v_offset: f64,
        /// Gain on w.
        w_gain: f64,
        /// Offset on w, rad/s.
        w_offset: f64,
    },
    /// Wheel speed target becomes `gain × target + offset` (rad/s) during `window`. Rapier.
    WheelFault {
        /// Wheel.
        wheel: Wheel,
        /// When.
        window: Window,
        /// Gain.
        gain: f64,
        /// Offset, rad/s.
        offset: f64,
    },
    /// Motor torque limit dropped to `limit` N·m during `window` (0: a dead,
    /// free-wheeling wheel). Rapier.
    TorqueLimit {
        /// Wheel.
        wheel: Wheel,
        /// When.
        window: Window,
        /// Limit, N·m.
        limit: f64,
    },
    /// Gaussian noise of standard deviations `sigma` on
    /// `[x, y, θ, vx, vy, yaw rate]` (m, m, rad, m/s, m/s, rad/s). Both plants.
    SensorNoise {
        /// When.
        window: Window,
        /// Standard deviations.
        sigma: [f64; 6],
    },
    /// A constant bias on `[x, y, θ, vx, vy, yaw rate]`. Both plants.
    SensorBias {
        /// When.
        window: Window,
        /// Biases.
        bias: [f64; 6],
    },
    /// Readings arrive `steps` control periods late. Both plants.
    SensorLatency {
        /// Delay in control periods.
        steps: usize,
    },
    /// Each reading is lost with `probability` (seeded) during `window`; the
    /// controller then gets the last reading that arrived. Both plants.
    SensorDropout {
        /// When.
        window: Window,
        /// Probability per control instant, in [0, 1].
        probability: f64,
    },
}

impl Disturbance {
    /// Whether it needs the rapier plant.
    pub fn needs_rapier(&self) -> bool {
        !matches!(
            self,
            Disturbance::CommandFault { .. }
                | Disturbance::SensorNoise { .. }
                | Disturbance::SensorBias { .. }
                | Disturbance::SensorLatency { .. }
                | Disturbance::SensorDropout { .. }
        )
    }

    /// The kind's name as written in world files.
    pub fn kind(&self) -> &'static str {
        match self {
            Disturbance::FrictionScale { .. } => "friction_scale",
            Disturbance::FrictionTelegraph { .. } => "friction_telegraph",
            Disturbance::Patch { .. } => "patch",
            Disturbance::Force { .. } => "force",
            Disturbance::Impulse { .. } => "impulse",
            Disturbance::CommandFault { .. } => "command_fault",
            Disturbance::WheelFault { .. } => "wheel_fault",
            Disturbance::TorqueLimit { .. } => "torque_limit",
            Disturbance::SensorNoise { .. } => "sensor_noise",
            Disturbance::SensorBias { .. } => "sensor_bias",
            Disturbance::SensorLatency { .. } => "sensor_latency",
            Disturbance::SensorDropout { .. } => "sensor_dropout",
        }
    }

    fn column_suffixes(&self) -> &'static [&'static str] {
        match self {
            Disturbance::FrictionScale { .. } | Disturbance::FrictionTelegraph { .. } => {
                &["friction_scale"]
            }
            Disturbance::Patch { .. } => &["patch_active", "patch_x", "patch_y"],
            Disturbance::Force { .. } => &["fx", "fy"],
            Disturbance::Impulse { .. } => &["impulse"],
            Disturbance::CommandFault { .. } => &["dv", "dw"],
            Disturbance::WheelFault { .. } => &["wheel_gain", "wheel_offset"],
            Disturbance::TorqueLimit { .. } => &["torque_limit"],
            Disturbance::SensorNoise { .. } => &[
                "noise_x",
                "noise_y",
                "noise_theta",
                "noise_vx",
                "noise_vy",
                "noise_yaw_rate",
            ],
            Disturbance::SensorBias { .. } => &[
                "bias_x",
                "bias_y",
                "bias_theta",
                "bias_vx",
                "bias_vy",
                "bias_yaw_rate",
            ],
            Disturbance::SensorLatency { .. } => &["latency"],
            Disturbance::SensorDropout { .. } => &["dropout"],
        }
    }
}

/// Draws the switching times of a telegraph on `[0, horizon]`.
pub fn telegraph_switches(rate: f64, seed: u64, horizon: f64) -> Vec<f64> {
    let mut rng = Rng::new(seed, 0x7465_6c65);
    let mut t = 0.0;
    let mut out = Vec::new();
    if rate <= 0.0 {
        return out;
    }
    loop {
        t += -(1.0 - rng.uniform()).ln() / rate;
        if t > horizon || out.len() >= 1_000_000 {
            return out;
        }
        out.push(t);
    }
}

fn to_plant_frame(frame: Frame, heading: f64, x: f64, y: f64) -> (f64, f64) {
    match frame {
        Frame::World => (x, y),
        Frame::Body => to_world(heading, x, y),
    }
}

fn translate(p: &Patch, dx: f64, dy: f64) -> Patch {
    match p {
        Patch::Rect {
            center,
            half_extents,
            angle,
            friction,
        } => Patch::Rect {
            center: [center[0] + dx, center[1] + dy],
            half_extents: *half_extents,
            angle: *angle,
            friction: *friction,
        },
        Patch::Disc {
            center,
            radius,
            friction,
        } => Patch::Disc {
            center: [center[0] + dx, center[1] + dy],
            radius: *radius,
            friction: *friction,
        },
        Patch::Polygon { vertices, friction } => Patch::Polygon {
            vertices: vertices.iter().map(|v| [v[0] + dx, v[1] + dy]).collect(),
            friction: *friction,
        },
    }
}

/// The runner's handle on the disturbances of one run.
#[derive(Clone, Debug)]
pub struct Injector {
    items: Vec<Disturbance>,
    /// First column of each item in `values`.
    offsets: Vec<usize>,
    columns: Vec<String>,
    values: Vec<f64>,
    rng: Rng,
    delayed: VecDeque<Measurement>,
    last_delivered: Option<Measurement>,
    impulse_done: Vec<bool>,
    base_patches: Option<Vec<Patch>>,
    base_torque: Option<[f64; 2]>,
    has_plant_items: bool,
    has_patches: bool,
}

impl Injector {
    /// An injector for `items`; `seed` drives noise and dropouts.
    pub fn new(items: Vec<Disturbance>, seed: u64) -> Self {
        let mut columns = Vec::new();
        let mut offsets = Vec::with_capacity(items.len());
        for (i, d) in items.iter().enumerate() {
            offsets.push(columns.len());
            columns.extend(d.column_suffixes().iter().map(|s| format!("d{i}_{s}")));
        }
        let values = vec![0.0; columns.len()];
        let has_plant_items = items.iter().any(Disturbance::needs_rapier);
        let has_patches = items.iter().any(|d| matches!(d, Disturbance::Patch { .. }));
        let impulse_done = vec![false; items.len()];
        Self {
            items,
            offsets,
            columns,
            values,
            rng: Rng::new(seed, 0x7365_6e73),
            delayed: VecDeque::new(),
            last_delivered: None,
            impulse_done,
            base_patches: None,
            base_torque: None,
            has_plant_items,
            has_patches,
        }
    }

    /// Whether there is nothing to inject.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Trace column names, in order.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Appends the current column values.
    #[inline]
    pub fn record(&self, row: &mut Vec<f64>) {
        row.extend_from_slice(&self.values);
    }

    /// Traction, forces, impulses, wheel faults and torque limits for the plant
    /// step that starts at `t`. Does nothing on a plant that is not rapier
    /// (validation refuses such worlds; this keeps hand-built ones harmless).
    pub fn before_step(&mut self, t: f64, dt: f64, plant: &mut dyn Plant) {
        if !self.has_plant_items {
            return;
        }
        let Some(p) = plant.as_rapier_mut() else {
            return;
        };
        let heading = p.measure().theta; // for body-frame forces and impulses
        let base_torque = *self.base_torque.get_or_insert_with(|| p.torque_limits());
        if self.has_patches && self.base_patches.is_none() {
            self.base_patches = Some(p.ground().patches.clone());
        }
        let mut scale = [1.0f64; 2];
        let mut force = [0.0f64; 2];
        let mut torque = base_torque;
        let (mut gain, mut offset) = ([1.0f64; 2], [0.0f64; 2]);
        let mut patches_changed = false;
        for (i, d) in self.items.iter().enumerate() {
            let o = self.offsets[i];
            match d {
                Disturbance::FrictionScale { wheel, scale: s } => {
                    let k = s.value(t).max(0.0);
                    apply(&mut scale, *wheel, |x| *x *= k);
                    self.values[o] = k;
                }
                Disturbance::FrictionTelegraph {
                    wheel,
                    low,
                    high,
                    switches,
                    ..
                } => {
                    let n = switches.partition_point(|s| *s <= t);
                    let k = if n % 2 == 0 { *high } else { *low };
                    apply(&mut scale, *wheel, |x| *x *= k);
                    self.values[o] = k;
                }
                Disturbance::Patch {
                    window, velocity, ..
                } => {
                    let active = window.contains(t);
                    let (dx, dy) = if active {
                        (
                            (t - window.from) * velocity[0],
                            (t - window.from) * velocity[1],
                        )
                    } else {
                        (0.0, 0.0)
                    };
                    let moving = velocity[0] != 0.0 || velocity[1] != 0.0;
                    patches_changed |= (self.values[o] != 0.0) != active || (active && moving);
                    self.values[o] = if active { 1.0 } else { 0.0 };
                    self.values[o + 1] = dx;
                    self.values[o + 2] = dy;
                }
                Disturbance::Force { frame, fx, fy } => {
                    let (x, y) = to_plant_frame(*frame, heading, fx.value(t), fy.value(t));
                    force[0] += x;
                    force[1] += y;
                    self.values[o] = x;
                    self.values[o + 1] = y;
                }
                Disturbance::Impulse {
                    time,
                    frame,
                    px,
                    py,
                } => {
                    // applied in the step that contains `time`
                    let due = !self.impulse_done[i] && *time < t + dt;
                    self.values[o] = 0.0;
                    if due {
                        let (x, y) = to_plant_frame(*frame, heading, *px, *py);
                        p.apply_impulse(x, y);
                        self.impulse_done[i] = true;
                        self.values[o] = x.hypot(y);
                    }
                }
                Disturbance::WheelFault {
                    wheel,
                    window,
                    gain: g,
                    offset: off,
                } => {
                    let active = window.contains(t);
                    if active {
                        apply(&mut gain, *wheel, |x| *x *= g);
                        apply(&mut offset, *wheel, |x| *x += off);
                    }
                    self.values[o] = if active { *g } else { 1.0 };
                    self.values[o + 1] = if active { *off } else { 0.0 };
                }
                Disturbance::TorqueLimit {
                    wheel,
                    window,
                    limit,
                } => {
                    let active = window.contains(t);
                    if active {
                        apply(&mut torque, *wheel, |x| *x = x.min(*limit));
                    }
                    self.values[o] = if active { *limit } else { f64::NAN };
                }
                _ => {}
            }
        }
        p.set_friction_scale(scale[0], scale[1]);
        p.set_external_force(force[0], force[1]);
        p.set_torque_limit(torque[0], torque[1]);
        p.set_wheel_speed_fault(gain, offset);
        if patches_changed {
            let base = self.base_patches.as_deref().unwrap_or(&[]);
            let list = p.patches_mut();
            list.clear();
            list.extend_from_slice(base);
            for (i, d) in self.items.iter().enumerate() {
                if let Disturbance::Patch { patch, .. } = d {
                    let o = self.offsets[i];
                    if self.values[o] != 0.0 {
                        list.push(translate(patch, self.values[o + 1], self.values[o + 2]));
                    }
                }
            }
        }
    }

    /// The command the plant receives for the intended command `cmd` at `t`.
    pub fn actuate(&mut self, t: f64, cmd: Command) -> Command {
        let mut out = cmd;
        for (i, d) in self.items.iter().enumerate() {
            if let Disturbance::CommandFault {
                window,
                v_gain,
                v_offset,
                w_gain,
                w_offset,
            } = d
            {
                let o = self.offsets[i];
                if window.contains(t) {
                    out = Command {
                        v: v_gain * out.v + v_offset,
                        w: w_gain * out.w + w_offset,
                    };
                }
                self.values[o] = out.v - cmd.v;
                self.values[o + 1] = out.w - cmd.w;
            }
        }
        out
    }

    /// What the sensors deliver at `t` for the true reading `m`.
    pub fn sense(&mut self, t: f64, m: Measurement) -> Measurement {
        let mut out = m;
        let mut dropped = false;
        for (i, d) in self.items.iter().enumerate() {
            let o = self.offsets[i];
            match d {
                Disturbance::SensorLatency { steps } => {
                    self.delayed.push_back(out);
                    let delivered = if self.delayed.len() > *steps {
                        self.delayed.pop_front().unwrap_or(out)
                    } else {
                        *self.delayed.front().unwrap_or(&out)
                    };
                    self.values[o] = (self.delayed.len() as f64).min(*steps as f64);
                    out = delivered;
                }
                Disturbance::SensorBias { window, bias } => {
                    let on = window.contains(t);
                    for (j, b) in bias.iter().enumerate() {
                        let b = if on { *b } else { 0.0 };
                        add(&mut out, j, b);
                        self.values[o + j] = b;
                    }
                }
                Disturbance::SensorNoise { window, sigma } => {
                    let on = window.contains(t);
                    for (j, s) in sigma.iter().enumerate() {
                        // draw always, so a window does not shift the stream
                        let n = self.rng.normal() * s;
                        let n = if on { n } else { 0.0 };
                        add(&mut out, j, n);
                        self.values[o + j] = n;
                    }
                }
                Disturbance::SensorDropout {
                    window,
                    probability,
                } => {
                    let u = self.rng.uniform();
                    let lost =
                        window.contains(t) && u < *probability && self.last_delivered.is_some();
                    self.values[o] = if lost { 1.0 } else { 0.0 };
                    dropped |= lost;
                }
                _ => {}
            }
        }
        if dropped {
            if let Some(last) = self.last_delivered {
                return last;
            }
        }
        self.last_delivered = Some(out);
        out
    }
}

#[inline]
fn apply(v: &mut [f64; 2], wheel: Wheel, f: impl Fn(&mut f64)) {
    for (x, on) in v.iter_mut().zip(wheel.mask()) {
        if on {
            f(x);
        }
    }
}

#[inline]
fn add(m: &mut Measurement, j: usize, v: f64) {
    match j {
        0 => m.x += v,
        1 => m.y += v,
        2 => m.theta += v,
        3 => m.vx += v,
        4 => m.vy += v,
        _ => m.yaw_rate += v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meas(x: f64) -> Measurement {
        Measurement {
            x,
            ..Measurement::default()
        }
    }

    #[test]
    fn latency_delays_by_k_readings() {
        let mut inj = Injector::new(vec![Disturbance::SensorLatency { steps: 3 }], 0);
        let out: Vec<f64> = (0..8)
            .map(|k| inj.sense(k as f64, meas(k as f64)).x)
            .collect();
        assert_eq!(out, vec![0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn dropout_holds_the_last_reading() {
        let w = Window {
            from: 0.0,
            until: f64::INFINITY,
        };
        let mut inj = Injector::new(
            vec![Disturbance::SensorDropout {
                window: w,
                probability: 1.0,
            }],
            0,
        );
        assert_eq!(inj.sense(0.0, meas(1.0)).x, 1.0); // nothing to hold yet
        assert_eq!(inj.sense(1.0, meas(2.0)).x, 1.0);
        assert_eq!(inj.sense(2.0, meas(3.0)).x, 1.0);
    }

    #[test]
    fn noise_has_its_standard_deviation_and_is_seeded() {
        let w = Window {
            from: 0.0,
            until: f64::INFINITY,
        };
        let sigma = [0.1, 0.2, 0.0, 0.0, 0.0, 0.05];
        let run = |seed| {
            let mut inj = Injector::new(vec![Disturbance::SensorNoise { window: w, sigma }], seed);
            (0..20_000)
                .map(|_| inj.sense(0.0, meas(0.0)))
                .collect::<Vec<_>>()
        };
        let a = run(1);
        assert_eq!(a, run(1));
        assert_ne!(a, run(2));
        let sd = |f: &dyn Fn(&Measurement) -> f64| {
            (a.iter().map(|m| f(m).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
        };
        // standard error of a standard deviation from n samples ≈ σ/√(2n) = 0.5 %
        assert!((sd(&|m| m.x) - 0.1).abs() < 0.003);
        assert!((sd(&|m| m.y) - 0.2).abs() < 0.006);
        assert!((sd(&|m| m.yaw_rate) - 0.05).abs() < 0.0015);
        assert_eq!(sd(&|m| m.theta), 0.0);
    }

    #[test]
    fn command_fault_scales_and_offsets_in_its_window() {
        let w = Window {
            from: 1.0,
            until: 2.0,
        };
        let mut inj = Injector::new(
            vec![Disturbance::CommandFault {
                window: w,
                v_gain: 0.5,
                v_offset: 0.1,
                w_gain: 1.0,
                w_offset: -0.2,
            }],
            0,
        );
        let c = Command { v: 2.0, w: 1.0 };
        assert_eq!(inj.actuate(0.5, c), c);
        assert_eq!(inj.actuate(1.5, c), Command { v: 1.1, w: 0.8 });
        assert_eq!(inj.columns(), &["d0_dv", "d0_dw"]);
        let mut row = Vec::new();
        inj.record(&mut row);
        assert!((row[0] + 0.9).abs() < 1e-12 && (row[1] + 0.2).abs() < 1e-12);
    }

    #[test]
    fn telegraph_switches_at_the_poisson_rate() {
        let s = telegraph_switches(2.0, 5, 5000.0);
        // mean 10 000 switches, standard deviation 100
        assert!((s.len() as f64 - 10_000.0).abs() < 400.0, "{}", s.len());
        assert!(s.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(s, telegraph_switches(2.0, 5, 5000.0));
    }
}
