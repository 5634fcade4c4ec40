//! The one validation step: raw world → resolved [`World`]. Every error names
//! the field path, the value and the allowed range.

use super::WorldError;
use super::raw::*;
use super::resolved::*;
use crate::math::Discretization;
use crate::signal::Signal;

type R<T> = Result<T, WorldError>;

fn finite(path: &str, v: f64) -> R<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(WorldError::invalid(path, v, "must be a finite number"))
    }
}

fn positive(path: &str, v: f64) -> R<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(WorldError::invalid(path, v, "must be > 0"))
    }
}

fn non_negative(path: &str, v: f64) -> R<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(WorldError::invalid(path, v, "must be ≥ 0"))
    }
}

fn range(path: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> R<f64> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(WorldError::invalid(path, v, allowed))
    }
}

fn power(path: &str, v: f64) -> R<f64> {
    if v.is_finite() && v > 1.0 && v <= 10.0 {
        Ok(v)
    } else {
        Err(WorldError::invalid(
            path,
            v,
            "must be in (1, 10] (Lemma 2 needs p > 1)",
        ))
    }
}

fn join(base: &str, field: &str) -> String {
    if base.is_empty() {
        field.to_string()
    } else {
        format!("{base}.{field}")
    }
}

fn pose(path: &str, p: Option<RawPose>, default: [f64; 3]) -> R<[f64; 3]> {
    let p = match p {
        None => return Ok(default),
        Some(p) => p,
    };
    Ok([
        finite(&join(path, "x"), p.x.unwrap_or(0.0))?,
        finite(&join(path, "y"), p.y.unwrap_or(0.0))?,
        finite(&join(path, "theta"), p.theta.unwrap_or(0.0))?,
    ])
}

fn discretization(d: Option<RawDiscretization>) -> Discretization {
    match d {
        Some(RawDiscretization::Explicit) => Discretization::Explicit,
        _ => Discretization::Implicit,
    }
}

/// Resolves a raw signal; `seed` and `slot` derive a noise seed when none is given.
pub(crate) fn signal(path: &str, s: &RawSignal, seed: u64, slot: &mut u64) -> R<Signal> {
    *slot += 1;
    Ok(match s {
        RawSignal::Constant { value } => Signal::Constant {
            value: finite(&join(path, "value"), *value)?,
        },
        RawSignal::Sine {
            amplitude,
            omega,
            phase,
            offset,
        } => Signal::Sine {
            amplitude: non_negative(&join(path, "amplitude"), *amplitude)?,
            omega: non_negative(&join(path, "omega"), *omega)?,
            phase: finite(&join(path, "phase"), phase.unwrap_or(0.0))?,
            offset: finite(&join(path, "offset"), offset.unwrap_or(0.0))?,
        },
        RawSignal::Cosine {
            amplitude,
            omega,
            phase,
            offset,
        } => Signal::Cosine {
            amplitude: non_negative(&join(path, "amplitude"), *amplitude)?,
            omega: non_negative(&join(path, "omega"), *omega)?,
            phase: finite(&join(path, "phase"), phase.unwrap_or(0.0))?,
            offset: finite(&join(path, "offset"), offset.unwrap_or(0.0))?,
        },
        RawSignal::Step {
            time,
            before,
            after,
        } => Signal::Step {
            time: non_negative(&join(path, "time"), *time)?,
            before: finite(&join(path, "before"), before.unwrap_or(0.0))?,
            after: finite(&join(path, "after"), *after)?,
        },
        RawSignal::Ramp {
            start,
            end,
            from,
            to,
        } => {
            let start = non_negative(&join(path, "start"), *start)?;
            let end = finite(&join(path, "end"), *end)?;
            if end <= start {
                return Err(WorldError::invalid(
                    join(path, "end"),
                    end,
                    format!("must be > start = {start}"),
                ));
            }
            Signal::Ramp {
                start,
                end,
                from: finite(&join(path, "from"), from.unwrap_or(0.0))?,
                to: finite(&join(path, "to"), *to)?,
            }
        }
        RawSignal::Sum { terms } => {
            if terms.is_empty() {
                return Err(WorldError::invalid(
                    join(path, "terms"),
                    "[]",
                    "must hold at least one signal",
                ));
            }
            let mut out = Vec::with_capacity(terms.len());
            for (i, t) in terms.iter().enumerate() {
                out.push(signal(&format!("{path}.terms[{i}]"), t, seed, slot)?);
            }
            Signal::Sum { terms: out }
        }
        RawSignal::Noise {
            amplitude,
            bandwidth,
            seed: own,
        } => Signal::noise(
            non_negative(&join(path, "amplitude"), *amplitude)?,
            positive(&join(path, "bandwidth"), *bandwidth)?,
            own.unwrap_or_else(|| seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(*slot)),
        ),
    })
}

/// The paper's Section 4 disturbances: `η_v = 0.4 cos 10t`, `η_w = 0.7 sin t`, `μ = 2`.
pub fn paper_disturbances() -> (Signal, Signal, Signal) {
    (
        Signal::Cosine {
            amplitude: 0.4,
            omega: 10.0,
            phase: 0.0,
            offset: 0.0,
        },
        Signal::Sine {
            amplitude: 0.7,
            omega: 1.0,
            phase: 0.0,
            offset: 0.0,
        },
        Signal::constant(2.0),
    )
}

/// Validates a raw world and applies every default.
pub fn validate(raw: RawWorld) -> R<World> {
    let seed = raw.seed.unwrap_or(0);
    let duration = range(
        "duration",
        raw.duration.unwrap_or(12.0),
        1e-6,
        1e6,
        "must be in (0, 1e6] s",
    )?;
    let dt = range(
        "dt",
        raw.dt.unwrap_or(0.001),
        1e-6,
        0.1,
        "must be in [1e-6, 0.1] s",
    )?;
    let steps = duration / dt;
    if steps > 1e8 {
        return Err(WorldError::invalid(
            "duration",
            duration,
            format!("duration/dt must be ≤ 1e8 steps (dt = {dt})"),
        ));
    }
    let control_every = raw.control_every.unwrap_or(1);
    if control_every == 0 || control_every > 10_000 {
        return Err(WorldError::invalid(
            "control_every",
            control_every,
            "must be an integer in [1, 10000]",
        ));
    }
    let record_every = raw.record_every.unwrap_or(1);
    if record_every == 0 {
        return Err(WorldError::invalid(
            "record_every",
            record_every,
            "must be an integer ≥ 1",
        ));
    }

    let rr = raw.robot.unwrap_or_default();
    let d = range(
        "robot.d",
        rr.d.unwrap_or(0.1),
        0.0,
        10.0,
        "must be in [0, 10] m",
    )?;
    let start = pose("robot.start", rr.start, [1.0, -1.0, 0.5])?;
    let sv = rr.start_velocity.unwrap_or_default();
    let start_velocity = [
        range(
            "robot.start_velocity.v",
            sv.v.unwrap_or(0.0),
            -100.0,
            100.0,
            "must be in [-100, 100] m/s",
        )?,
        range(
            "robot.start_velocity.w",
            sv.w.unwrap_or(0.0),
            -100.0,
            100.0,
            "must be in [-100, 100] rad/s",
        )?,
    ];
    let robot = Robot {
        d,
        start,
        start_velocity,
    };

    let mut slot = 0u64;
    let reference = match raw.reference {
        None => ReferenceSpec::Circle {
            v_d: 5.0,
            w_d: 1.0,
            start: [0.0; 3],
        },
        Some(RawReference::Circle { v_d, w_d, start }) => {
            let v_d = range(
                "reference.v_d",
                v_d.unwrap_or(5.0),
                1e-6,
                100.0,
                "must be in (0, 100] m/s",
            )?;
            let w_d = finite("reference.w_d", w_d.unwrap_or(1.0))?;
            if w_d == 0.0 || w_d.abs() > 100.0 {
                return Err(WorldError::invalid(
                    "reference.w_d",
                    w_d,
                    "must be non-zero with |w_d| ≤ 100 rad/s (a straight line is a \"profile\" reference with w_d = 0)",
                ));
            }
            ReferenceSpec::Circle {
                v_d,
                w_d,
                start: pose("reference.start", start, [0.0; 3])?,
            }
        }
        Some(RawReference::Profile { v_d, w_d, start }) => ReferenceSpec::Profile {
            v_d: signal("reference.v_d", &v_d, seed, &mut slot)?,
            w_d: signal("reference.w_d", &w_d, seed, &mut slot)?,
            start: pose("reference.start", start, [0.0; 3])?,
        },
    };

    let plant = match raw.plant {
        None => {
            let (eta_v, eta_w, mu) = paper_disturbances();
            PlantSpec::Kinematic { eta_v, eta_w, mu }
        }
        Some(RawPlant::Kinematic { eta_v, eta_w, mu }) => {
            let (dv, dw, dm) = paper_disturbances();
            let mut sig = |p: &str, s: Option<RawSignal>, def: Signal| match s {
                None => Ok(def),
                Some(s) => signal(p, &s, seed, &mut slot),
            };
            PlantSpec::Kinematic {
                eta_v: sig("plant.eta_v", eta_v, dv)?,
                eta_w: sig("plant.eta_w", eta_w, dw)?,
                mu: sig("plant.mu", mu, dm)?,
            }
        }
        Some(RawPlant::Rapier {
            robot,
            ground,
            physics,
        }) => PlantSpec::Rapier(super::validate_rapier::rapier(robot, ground, physics, dt)?),
    };

    let observer = match raw.observer {
        None => default_observer(),
        Some(RawObserver::PredefinedTime {
            k01,
            k02,
            p,
            k03,
            t_c01,
            t_c02,
            eps01,
            eps11,
            eps02,
            eps12,
            eps03,
            eps13,
            clamp_to_bounds,
            discretization: disc,
        }) => ObserverSpec::PredefinedTime {
            clamp_to_bounds: clamp_to_bounds.unwrap_or(false),
            k01: positive("observer.k01", k01.unwrap_or(5.0))?,
            k02: positive("observer.k02", k02.unwrap_or(2.0))?,
            p: power("observer.p", p.unwrap_or(2.0))?,
            k03: positive("observer.k03", k03.unwrap_or(20.0))?,
            t_c01: positive("observer.t_c01", t_c01.unwrap_or(0.1))?,
            t_c02: positive("observer.t_c02", t_c02.unwrap_or(0.1))?,
            eps01: non_negative("observer.eps01", eps01.unwrap_or(0.4))?,
            eps11: non_negative("observer.eps11", eps11.unwrap_or(0.4))?,
            eps02: non_negative("observer.eps02", eps02.unwrap_or(0.7))?,
            eps12: non_negative("observer.eps12", eps12.unwrap_or(0.7))?,
            eps03: non_negative("observer.eps03", eps03.unwrap_or(2.0))?,
            eps13: non_negative("observer.eps13", eps13.unwrap_or(2.0))?,
            discretization: discretization(disc),
        },
        Some(RawObserver::Eso { omega_o }) => {
            let omega_o = positive("observer.omega_o", omega_o.unwrap_or(40.0))?;
            let h = dt * control_every as f64;
            // Explicit Euler of the ESO is stable only for ω_o h < 1 (poles at −ω_o).
            if omega_o * h >= 1.0 {
                return Err(WorldError::invalid(
                    "observer.omega_o",
                    omega_o,
                    format!(
                        "must be < 1/(control period) = {:.3} rad/s for a stable discrete ESO",
                        1.0 / h
                    ),
                ));
            }
            ObserverSpec::Eso { omega_o }
        }
        Some(RawObserver::Oracle {}) => ObserverSpec::Oracle,
    };

    let controller = match raw.controller {
        None => default_controller(),
        Some(RawController::Paper {
            k01,
            k02,
            p,
            t_c03,
            t_c04,
            t_c05,
            w_min,
            mu_hat_dot,
            redesign,
            boundary_layer,
            discretization: disc,
        }) => ControllerSpec::Paper {
            boundary_layer: {
                let bl = boundary_layer.unwrap_or([0.0; 3]);
                for (i, v) in bl.iter().enumerate() {
                    range(
                        &format!("controller.boundary_layer[{i}]"),
                        *v,
                        0.0,
                        10.0,
                        "must be in [0, 10]",
                    )?;
                }
                bl
            },
            k01: positive("controller.k01", k01.unwrap_or(5.0))?,
            k02: positive("controller.k02", k02.unwrap_or(2.0))?,
            p: power("controller.p", p.unwrap_or(2.0))?,
            t_c03: positive("controller.t_c03", t_c03.unwrap_or(1.0))?,
            t_c04: positive("controller.t_c04", t_c04.unwrap_or(2.0))?,
            t_c05: positive("controller.t_c05", t_c05.unwrap_or(3.0))?,
            w_min: positive("controller.w_min", w_min.unwrap_or(0.05))?,
            mu_hat_dot: mu_hat_dot.unwrap_or(true),
            redesign: redesign.unwrap_or(false),
            discretization: discretization(disc),
        },
        Some(RawController::Point {
            k01,
            k02,
            p,
            t_c,
            discretization: disc,
        }) => {
            if d <= 0.0 {
                return Err(WorldError::invalid(
                    "robot.d",
                    d,
                    "must be > 0 for the point-tracking law (it steers P through d)",
                ));
            }
            ControllerSpec::Point {
                k01: positive("controller.k01", k01.unwrap_or(5.0))?,
                k02: positive("controller.k02", k02.unwrap_or(2.0))?,
                p: power("controller.p", p.unwrap_or(2.0))?,
                t_c: positive("controller.t_c", t_c.unwrap_or(1.0))?,
                discretization: discretization(disc),
            }
        }
        Some(RawController::Kanayama { k_x, k_y, k_theta }) => ControllerSpec::Kanayama {
            k_x: non_negative("controller.k_x", k_x.unwrap_or(2.0))?,
            k_y: non_negative("controller.k_y", k_y.unwrap_or(0.2))?,
            k_theta: non_negative("controller.k_theta", k_theta.unwrap_or(0.8))?,
        },
    };

    let rapier = matches!(plant, PlantSpec::Rapier(_));
    let disturbances = super::validate_disturbance::disturbances(
        raw.disturbances.unwrap_or_default(),
        rapier,
        seed,
        duration,
    )?;

    let rm = raw.metrics.unwrap_or_default();
    let tol_estimate = positive("metrics.tol_estimate", rm.tol_estimate.unwrap_or(0.05))?;
    let b = bounds(&observer, &controller, tol_estimate);
    let tail_default = b.t05.filter(|t| *t < duration).unwrap_or(0.5 * duration);
    let tail_start = match rm.tail_start {
        None => tail_default,
        Some(t) => range(
            "metrics.tail_start",
            t,
            0.0,
            duration,
            &format!("must be in [0, duration = {duration}] s"),
        )?,
    };
    let metrics = Metrics {
        tol_x_e: positive("metrics.tol_x_e", rm.tol_x_e.unwrap_or(0.15))?,
        tol_y_e: positive("metrics.tol_y_e", rm.tol_y_e.unwrap_or(0.05))?,
        tol_theta_e: positive("metrics.tol_theta_e", rm.tol_theta_e.unwrap_or(0.01))?,
        tol_estimate,
        tail_start,
    };

    Ok(World {
        name: raw.name.unwrap_or_else(|| "world".to_string()),
        description: raw.description.unwrap_or_default(),
        seed,
        duration,
        dt,
        control_every,
        record_every,
        robot,
        reference,
        plant,
        observer,
        controller,
        disturbances,
        metrics,
    })
}

fn default_observer() -> ObserverSpec {
    ObserverSpec::PredefinedTime {
        k01: 5.0,
        k02: 2.0,
        p: 2.0,
        k03: 20.0,
        t_c01: 0.1,
        t_c02: 0.1,
        eps01: 0.4,
        eps11: 0.4,
        eps02: 0.7,
        eps12: 0.7,
        eps03: 2.0,
        eps13: 2.0,
        clamp_to_bounds: false,
        discretization: Discretization::Implicit,
    }
}

fn default_controller() -> ControllerSpec {
    ControllerSpec::Paper {
        k01: 5.0,
        k02: 2.0,
        p: 2.0,
        t_c03: 1.0,
        t_c04: 2.0,
        t_c05: 3.0,
        w_min: 0.05,
        mu_hat_dot: true,
        redesign: false,
        boundary_layer: [0.0; 3],
        discretization: Discretization::Implicit,
    }
}
