//! Each disturbance kind's effect on a plant, against the law it should obey.

mod common;
use common::*;

use skidpad::disturbance::{Disturbance, Frame, Injector, Wheel, Window};
use skidpad::plant::rapier::{GroundConfig, RapierConfig, RapierPlant};
use skidpad::plant::{Command, Plant};
use skidpad::signal::Signal;

const DT: f64 = 1e-3;
const ALWAYS: Window = Window {
    from: 0.0,
    until: f64::INFINITY,
};

/// A robot on uniform ground `mu` with a caster of friction `caster_mu`.
fn robot(mu: f64, caster_mu: f64) -> RapierPlant {
    let mut cfg = RapierConfig {
        ground: GroundConfig::uniform(mu),
        ..RapierConfig::default()
    };
    cfg.robot.caster_friction = caster_mu;
    RapierPlant::new(&cfg, 0.1, [0.0, 0.0, 0.0]).expect("builds")
}

/// Steps `p` for `seconds` with `cmd` through the injector; returns (t, P's measurement) samples.
fn drive(
    p: &mut RapierPlant,
    inj: &mut Injector,
    cmd: Command,
    seconds: f64,
) -> Vec<(f64, skidpad::plant::Measurement)> {
    let n = (seconds / DT).round() as usize;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let t = p.time();
        inj.before_step(t, DT, p);
        let c = inj.actuate(t, cmd);
        p.step(c, DT).expect("no divergence");
        let _ = k;
        out.push((p.time(), p.measure()));
    }
    out
}

#[test]
fn a_lateral_impulse_moves_the_robot_by_impulse_over_mass() {
    // Frictionless ground and caster: nothing resists the push.
    let mut p = robot(0.0, 0.0);
    let m = p.robot().total_mass();
    let j = 6.0; // N·s, world +y
    let mut inj = Injector::new(
        vec![Disturbance::Impulse {
            time: 0.1,
            frame: Frame::World,
            px: 0.0,
            py: j,
        }],
        0,
    );
    let s = drive(&mut p, &mut inj, Command::default(), 0.1 + 1e-9);
    let _ = s;
    // The push acts behind the axle (at the chassis centre of mass), so the robot
    // also yaws; the system's centre of mass moves exactly at J/m (momentum).
    let com = |p: &RapierPlant| {
        let (c, a, r) = (p.chassis_position(), p.axle_position(), p.robot());
        let m = r.total_mass();
        [
            (r.chassis_mass * c[0] + 2.0 * r.wheel_mass * a[0]) / m,
            (r.chassis_mass * c[1] + 2.0 * r.wheel_mass * a[1]) / m,
        ]
    };
    let before = com(&p);
    drive(&mut p, &mut inj, Command::default(), 1.0);
    let after = com(&p);
    let expected = j / m * 1.0; // Δv = J/m, for 1 s more
    let moved = after[1] - before[1];
    assert!(
        (moved - expected).abs() < 0.01 * expected,
        "centre of mass moved {moved} m, J/m·t = {expected} m"
    );
    assert!((after[0] - before[0]).abs() < 0.01 * expected);
}

#[test]
fn a_constant_world_force_accelerates_at_force_over_mass() {
    let mut p = robot(0.0, 0.0);
    let m = p.robot().total_mass();
    let f = 6.0;
    let mut inj = Injector::new(
        vec![Disturbance::Force {
            frame: Frame::World,
            fx: Signal::constant(f),
            fy: Signal::constant(0.0),
        }],
        0,
    );
    let s = drive(&mut p, &mut inj, Command::default(), 2.0);
    let x = s.last().unwrap().1.x - 0.0;
    let expected = 0.5 * f / m * 4.0; // ½ a t² over 2 s
    assert!((x - expected).abs() < 0.02 * expected, "{x} vs {expected}");
}

#[test]
fn a_torque_limit_drop_caps_the_acceleration() {
    let mut p = robot(0.9, 0.02);
    let r = p.robot().wheel_radius;
    let tau = 0.5;
    let mut inj = Injector::new(
        vec![Disturbance::TorqueLimit {
            wheel: Wheel::Both,
            window: ALWAYS,
            limit: tau,
        }],
        0,
    );
    let s = drive(&mut p, &mut inj, Command { v: 3.0, w: 0.0 }, 1.0);
    let speed = |i: usize| s[i].1.vx;
    let (i0, i1) = (200, 900);
    let a = (speed(i1) - speed(i0)) / (s[i1].0 - s[i0].0);
    // 2τ/r of drive force on the chassis and the wheels' rotational inertia, less the caster's drag.
    let cfg = p.robot();
    let inertia = 2.0 * 0.5 * cfg.wheel_mass * r * r / (r * r);
    let m_eff = cfg.total_mass() + inertia;
    let caster_load = cfg.total_mass() * 9.81 * (1.0 - cfg.driven_load_share());
    let expected = (2.0 * tau / r - cfg.caster_friction * caster_load) / m_eff;
    assert!(
        (a - expected).abs() < 0.05 * expected,
        "a = {a}, predicted {expected}"
    );
    // far below what traction alone would allow (≈ 6.7 m/s²)
    assert!(a < 1.0);
}

#[test]
fn friction_scale_is_equivalent_to_a_lower_friction_ground() {
    let accel = |mu: f64, scale: f64| {
        let mut p = robot(mu, 0.02);
        let mut inj = Injector::new(
            vec![Disturbance::FrictionScale {
                wheel: Wheel::Both,
                scale: Signal::constant(scale),
            }],
            0,
        );
        let s = drive(&mut p, &mut inj, Command { v: 5.0, w: 0.0 }, 1.0);
        (s[900].1.vx - s[200].1.vx) / (s[900].0 - s[200].0)
    };
    let (a_scaled, a_low) = (accel(1.0, 0.05), accel(0.05, 1.0));
    assert!(
        (a_scaled - a_low).abs() < 0.01 * a_low,
        "{a_scaled} vs {a_low}"
    );
    assert!(a_low < 0.5, "traction-limited on μ = 0.05: {a_low}");
}

#[test]
fn a_dead_left_wheel_turns_the_robot_left() {
    let mut p = robot(0.9, 0.02);
    let mut inj = Injector::new(
        vec![Disturbance::TorqueLimit {
            wheel: Wheel::Left,
            window: ALWAYS,
            limit: 0.0,
        }],
        0,
    );
    let s = drive(&mut p, &mut inj, Command { v: 1.0, w: 0.0 }, 1.0);
    let th = s.last().unwrap().1.theta;
    assert!(
        th > 0.2,
        "heading {th} rad: the right wheel pushes, the left drags"
    );
}

#[test]
fn a_patch_appears_and_moves_where_it_is_told() {
    let mut p = robot(0.9, 0.02);
    let patch = skidpad::plant::rapier::Patch::Disc {
        center: [-3.0, 0.0],
        radius: 1.0,
        friction: 0.1,
    };
    let mut inj = Injector::new(
        vec![Disturbance::Patch {
            patch,
            window: Window {
                from: 0.5,
                until: 2.0,
            },
            velocity: [2.0, 0.0],
        }],
        0,
    );
    // parked robot; the disc reaches the wheels at x = 0 ± 1 after 1 s of travel (t = 1.5)
    let mut seen = Vec::new();
    for _ in 0..2500 {
        let t = p.time();
        inj.before_step(t, DT, &mut p);
        p.step(Command::default(), DT).unwrap();
        seen.push((t, p.wheel_states()[0].mu_ground));
    }
    let at = |time: f64| seen.iter().find(|(t, _)| *t >= time).unwrap().1;
    assert!((at(0.6) - 0.9).abs() < 1e-6, "patch still 2.8 m away");
    assert!(
        (at(1.6) - 0.1).abs() < 1e-6,
        "patch centre at x = −0.8 covers the wheel"
    );
    assert!((at(2.2) - 0.9).abs() < 1e-6, "patch gone after `until`");
}

#[test]
fn a_command_fault_on_the_kinematic_plant_is_seen_as_slip() {
    // The plant gets half the forward speed: the observer sees η_v = v/2 on top of the signal.
    let w = world_from(
        r#"{"duration": 8, "disturbances": [{"type": "command_fault", "from": 2, "v_gain": 0.5}]}"#,
    );
    let (out, _) = run(&w);
    assert!(out.stopped.is_none(), "{:?}", out.stopped);
    let tr = &out.trace;
    let (v, ev, evh, dv) = (
        col(tr, "v"),
        col(tr, "eta_v"),
        col(tr, "eta_v_hat"),
        col(tr, "d0_dv"),
    );
    // RMS, not max: the fault makes η_v depend on v itself, and the loop that
    // compensates it oscillates (v swings 8–12 m/s), with short estimation spikes.
    let rms = rms_from(tr, 4.0, |i| (evh[i] - ev[i]) - 0.5 * v[i]);
    assert!(rms < 0.1, "RMS of η̂_v − η_v − v/2 = {rms}");
    let i = tr.len() - 1;
    assert!(
        (dv[i] + 0.5 * v[i]).abs() < 1e-12,
        "the trace names the cause"
    );
    assert_eq!(dv[100], 0.0, "no fault before 2 s");
}

#[test]
fn sensor_noise_reaches_the_controller_not_the_recorded_truth() {
    let w = world_from(
        r#"{"duration": 3, "seed": 4, "disturbances": [{"type": "sensor_noise", "position": 0.01, "yaw_rate": 0.02}]}"#,
    );
    let (out, _) = run(&w);
    let tr = &out.trace;
    let n = col(tr, "d0_noise_x");
    let sd = (n.iter().map(|v| v * v).sum::<f64>() / n.len() as f64).sqrt();
    assert!((sd - 0.01).abs() < 0.001, "σ = {sd}");
    // the recorded errors stay those of the true pose: x_e from x, y, θ exactly
    let (x, y, th, xd, yd, xe) = (
        col(tr, "x"),
        col(tr, "y"),
        col(tr, "theta"),
        col(tr, "x_d"),
        col(tr, "y_d"),
        col(tr, "x_e"),
    );
    let i = tr.len() / 2;
    let (c, s) = (th[i].cos(), th[i].sin());
    assert!((xe[i] - (c * (xd[i] - x[i]) + s * (yd[i] - y[i]))).abs() < 1e-9);
    // the same seed gives the same noise
    let (again, _) = run(&w);
    assert_eq!(col(&again.trace, "d0_noise_x"), n);
}

#[test]
fn sensor_latency_delays_what_the_observer_sees() {
    // Kanayama does not feed the estimates back, so the loop survives the delay
    // and the observer's lag can be measured: η̂_w follows η_w = 0.7 sin t about
    // 20 ms late, an error of about 0.7 · 0.02 = 0.014 rad/s RMS-scale.
    let text = |lat: &str| {
        format!(
            r#"{{"duration": 6, "controller": {{"type": "kanayama"}}, "disturbances": [{lat}]}}"#
        )
    };
    let (out, s) = run(&world_from(&text(
        r#"{"type": "sensor_latency", "steps": 20}"#,
    )));
    assert!(out.stopped.is_none());
    assert_eq!(*col(&out.trace, "d0_latency").last().unwrap(), 20.0);
    let (_, base) = run(&world_from(&text(r#"{"type": "sensor_bias"}"#)));
    assert!(
        s.estimation.eta_w.rms > 5.0 * base.estimation.eta_w.rms,
        "{} vs {}",
        s.estimation.eta_w.rms,
        base.estimation.eta_w.rms
    );
    // The paper's loop, by contrast, diverges with 3 control periods of delay from
    // the paper's start (the deadbeat observer compensates a stale slip): the run
    // stops cleanly with its reason and keeps its trace.
    let (out, _) = run(&world_from(
        r#"{"duration": 2, "disturbances": [{"type": "sensor_latency", "steps": 3}]}"#,
    ));
    let stop = out.stopped.expect("diverges");
    assert!(stop.reason.contains("diverged") && stop.t < 0.5, "{stop:?}");
    assert!(out.trace.len() > 10);
}

#[test]
fn traction_disturbances_are_refused_on_the_kinematic_plant() {
    for kind in [
        r#"{"type": "force", "fx": {"type": "constant", "value": 1}, "fy": {"type": "constant", "value": 0}}"#,
        r#"{"type": "friction_scale", "scale": {"type": "constant", "value": 0.5}}"#,
        r#"{"type": "dead_wheel", "wheel": "left"}"#,
    ] {
        let text =
            format!(r#"{{"disturbances": [{{"type": "sensor_latency", "steps": 1}}, {kind}]}}"#);
        let e = skidpad::world::parse_world(&text, "w.json").expect_err(kind);
        assert_eq!(e.path(), Some("disturbances[1].type"), "{e}");
        assert!(e.to_string().contains("rapier"), "{e}");
    }
}

#[test]
fn disturbance_values_are_validated() {
    for (d, path) in [
        (
            r#"{"type": "sensor_dropout", "probability": 1.5}"#,
            "disturbances[0].probability",
        ),
        (
            r#"{"type": "command_fault", "from": 3, "until": 2}"#,
            "disturbances[0].until",
        ),
        (
            r#"{"type": "sensor_latency", "steps": 0}"#,
            "disturbances[0].steps",
        ),
        (
            r#"{"type": "sensor_noise", "position": -1}"#,
            "disturbances[0].position",
        ),
    ] {
        let e = skidpad::world::parse_world(&format!(r#"{{"disturbances": [{d}]}}"#), "w.json")
            .expect_err(d);
        assert_eq!(e.path(), Some(path), "{e}");
    }
}
