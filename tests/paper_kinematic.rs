//! The paper's convergence claims on the kinematic plant, checked against the
//! bounds of MATH.md §6–8, not against earlier output.

mod common;
use common::*;

#[test]
fn paper_fig7_settles_as_the_theorems_promise() {
    let w = world("paper-fig7");
    let (out, s) = run(&w);
    assert!(out.stopped.is_none(), "{:?}", out.stopped);
    let tr = &out.trace;
    let (xe, ye, th) = (col(tr, "x_e"), col(tr, "y_e"), col(tr, "theta_e"));
    let mu = col(tr, "mu");
    let b = s.bounds;
    let t03 = b.t03.unwrap();
    // θ_e ≤ 0.01 rad from before T03 on (Theorem 1).
    let worst_theta = worst_from(tr, t03, |i| th[i]);
    assert!(worst_theta <= 0.01, "θ_e after T03 = {t03}: {worst_theta}");
    let settled = s.errors.theta_e.settling_time.unwrap();
    assert!(settled < t03, "θ_e settled at {settled}, after T03 = {t03}");
    // From the paper's T05 = 6.5 s on: |y_e| ≤ 0.05 m and x_e within 0.15 m of −(μ/w_d + d).
    let (w_d, d) = (1.0, 0.1);
    let worst_y = worst_from(tr, 6.5, |i| ye[i]);
    let worst_x = worst_from(tr, 6.5, |i| xe[i] + (mu[i] / w_d + d));
    assert!(worst_y <= 0.05, "y_e after 6.5 s: {worst_y}");
    assert!(worst_x <= 0.15, "x_e − offset after 6.5 s: {worst_x}");
    // Every error settled before T05 (E6's total bound), to its expected value.
    let t05 = b.t05.unwrap();
    for (name, e) in [
        ("x_e", &s.errors.x_e),
        ("y_e", &s.errors.y_e),
        ("theta_e", &s.errors.theta_e),
    ] {
        let st = e.settling_time.unwrap_or(f64::INFINITY);
        assert!(st < t05, "{name} settled at {st}, T05 = {t05}");
    }
    // RMS of the estimation errors of η̂_w and μ̂ after 1 s below 0.1.
    let (ew, ewh, m, mh) = (
        col(tr, "eta_w"),
        col(tr, "eta_w_hat"),
        &mu,
        col(tr, "mu_hat"),
    );
    let rms_w = rms_from(tr, 1.0, |i| ewh[i] - ew[i]);
    let rms_mu = rms_from(tr, 1.0, |i| mh[i] - m[i]);
    assert!(rms_w < 0.1 && rms_mu < 0.1, "rms η̂_w {rms_w}, μ̂ {rms_mu}");
    // The summary's predicted offset is −(μ/w_d + d) = −2.1 and matches the measurement.
    let off = s.steady_offset.unwrap();
    assert!((off.predicted + 2.1).abs() < 1e-9, "{}", off.predicted);
    assert!(off.difference.abs() < 0.15, "{}", off.difference);
    assert!(s.checks.iter().all(|c| c.pass), "{:#?}", s.checks);
}

#[test]
fn each_estimate_is_inside_its_tolerance_after_its_bound() {
    let w = world("paper-fig7");
    let (out, s) = run(&w);
    let tr = &out.trace;
    let tol = w.metrics.tol_estimate;
    let (t01, t02) = (s.bounds.t01.unwrap(), s.bounds.t02.unwrap());
    for (est, truth, from) in [
        ("eta_w_hat", "eta_w", t01),
        ("mu_hat", "mu", t02),
        ("eta_v_hat", "eta_v", t02),
    ] {
        let (a, b) = (col(tr, est), col(tr, truth));
        let worst = worst_from(tr, from, |i| a[i] - b[i]);
        assert!(worst <= tol, "{est} after {from}: {worst} > {tol}");
        // and the start error was real: the observer had something to do
        assert!((a[0] - b[0]).abs() > 10.0 * tol || truth == "eta_v" || truth == "eta_w");
    }
    // μ starts far from its estimate (μ = 2, μ̂(0) = 0), so this is a real convergence.
    let (m, mh) = (col(tr, "mu"), col(tr, "mu_hat"));
    assert!((m[0] - mh[0]).abs() > 1.0);
}

#[test]
fn shorter_predefined_times_settle_earlier() {
    let (_, s7) = run(&world("paper-fig7"));
    let (out9, s9) = run(&world("paper-fig9"));
    assert!(out9.stopped.is_none());
    assert!(s9.bounds.t05.unwrap() < s7.bounds.t05.unwrap());
    for c in &s9.checks {
        assert!(c.pass, "{c:?}");
    }
    let (a, b) = (
        s9.errors.x_e.settling_time.unwrap(),
        s7.errors.x_e.settling_time.unwrap(),
    );
    assert!(a < b, "fig9 x_e settled at {a}, fig7 at {b}");
    assert!(a < s9.bounds.t05.unwrap());
}

#[test]
fn point_tracking_zeroes_the_position_with_the_crab_angle() {
    let w = world("point-circle");
    let (out, s) = run(&w);
    let tr = &out.trace;
    let bound = s.bounds.t05.unwrap();
    let (xe, ye, th, mu) = (
        col(tr, "x_e"),
        col(tr, "y_e"),
        col(tr, "theta_e"),
        col(tr, "mu"),
    );
    assert!(worst_from(tr, bound, |i| xe[i]) < 0.01);
    assert!(worst_from(tr, bound, |i| ye[i]) < 0.01);
    // θ_e = asin((μ + d w_d) / v_d) (MATH.md §8), here asin(2.1 / 5)
    let (v_d, w_d, d) = (5.0, 1.0, 0.1);
    let worst = worst_from(tr, bound, |i| th[i] - ((mu[i] + d * w_d) / v_d).asin());
    assert!(worst < 0.01, "crab angle off by {worst}");
    assert!(((2.1f64 / 5.0).asin() - 0.4334).abs() < 1e-4);
}

#[test]
fn section_3_3_redesign_leaves_a_measured_residual() {
    // Erratum E7: x_e = y_e = θ_e = 0 together is impossible when μ + d w_d ≠ 0.
    let w = world("paper-fig10");
    let (out, s) = run(&w);
    assert!(out.stopped.is_none());
    let r = s
        .redesign_residual
        .expect("the summary reports the residual");
    assert!(r.is_finite());
    // Reported, not claimed zero: with μ + d w_d = 2.1 the position error cannot vanish
    // while θ_e does; θ_e itself still settles.
    assert!(r > 0.1, "residual {r}");
    assert!(s.errors.theta_e.tail_max_abs < 0.01);
}

#[test]
fn clockwise_circle_is_tracked() {
    let w = world("clockwise");
    let (out, s) = run(&w);
    assert!(out.stopped.is_none());
    let tr = &out.trace;
    let (ye, th) = (col(tr, "y_e"), col(tr, "theta_e"));
    let t05 = s.bounds.t05.unwrap();
    assert!(worst_from(tr, t05, |i| ye[i]) < 0.05);
    assert!(worst_from(tr, s.bounds.t03.unwrap(), |i| th[i]) < 0.01);
    // the yaw-slip step at 5 s breaks Assumption 1, and the summary says so
    let a = s.assumption1.unwrap();
    assert!(!a.eta_w.holds && a.eta_w.max_abs_rate > 100.0);
    assert!(a.mu.holds);
}

#[test]
fn paper_run_breaks_assumption_1_on_eta_v_and_says_so() {
    // MATH.md §10: |η̇_v| = 4 > ε11 = 0.4.
    let (_, s) = run(&world("paper-fig7"));
    let a = s.assumption1.unwrap();
    assert!(!a.eta_v.holds);
    assert!(
        (a.eta_v.max_abs_rate - 4.0).abs() < 0.01,
        "{}",
        a.eta_v.max_abs_rate
    );
    assert!(a.eta_w.holds && a.mu.holds);
}

#[test]
fn paper_controller_refuses_a_straight_reference() {
    let w = world_from(
        r#"{"reference": {"type": "profile", "v_d": {"type": "constant", "value": 1.0},
             "w_d": {"type": "ramp", "start": 2.0, "end": 4.0, "from": 0.5, "to": 0.0}}}"#,
    );
    let err = skidpad::sim::Simulation::new(&w)
        .err()
        .expect("must refuse");
    let msg = err.to_string();
    assert!(msg.contains("w_min") && msg.contains("point"), "{msg}");
}

#[test]
fn dropping_the_mu_hat_dot_term_still_converges() {
    let mut text: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/worlds/paper-fig7.json"
        ))
        .unwrap(),
    )
    .unwrap();
    text["controller"]["mu_hat_dot"] = serde_json::Value::Bool(false);
    let w = world_from(&text.to_string());
    let (_, s) = run(&w);
    assert!(s.checks.iter().all(|c| c.pass), "{:#?}", s.checks);
}

#[test]
fn oracle_and_eso_observers_close_the_loop() {
    for obs in [r#"{"type": "oracle"}"#, r#"{"type": "eso", "omega_o": 40}"#] {
        let w = world_from(&format!(r#"{{"observer": {obs}}}"#));
        let (out, s) = run(&w);
        assert!(out.stopped.is_none());
        assert!(
            s.errors.y_e.tail_max_abs < 0.05,
            "{obs}: {}",
            s.errors.y_e.tail_max_abs
        );
        assert!(s.errors.theta_e.tail_max_abs < 0.01, "{obs}");
    }
}

#[test]
fn implicit_discretisation_removes_the_sign_terms_chattering() {
    // README: on paper-fig7 the implicit Φ takes TV(w) from ~23 000 to ~7 rad/s
    // and the estimation errors down 10–100× against explicit Euler of the law.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/paper-fig7.json"
    ))
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["controller"]["discretization"] = serde_json::json!("explicit");
    v["observer"]["discretization"] = serde_json::json!("explicit");
    let (_, explicit) = run(&world_from(&v.to_string()));
    let (_, implicit) = run(&world("paper-fig7"));
    assert!(
        explicit.control.tv_w > 1000.0 * implicit.control.tv_w,
        "{} vs {}",
        explicit.control.tv_w,
        implicit.control.tv_w
    );
    for (e, i) in [
        (
            explicit.estimation.eta_w.max_abs,
            implicit.estimation.eta_w.max_abs,
        ),
        (
            explicit.estimation.mu.max_abs,
            implicit.estimation.mu.max_abs,
        ),
    ] {
        assert!(e > 10.0 * i, "explicit {e}, implicit {i}");
    }
}
