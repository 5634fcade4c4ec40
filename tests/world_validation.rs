//! One test per validation error: each names the field path, the value and
//! what is allowed, in one line, and never panics.

use skidpad::world::{WorldError, parse_world};

fn err(text: &str) -> WorldError {
    match parse_world(text, "w.json") {
        Ok(_) => panic!("accepted: {text}"),
        Err(e) => e,
    }
}

/// Asserts the error is one line naming `path`, `value` and a fragment of the allowed range.
fn check(text: &str, path: &str, value: &str, allowed: &str) {
    let e = err(text);
    let msg = e.to_string();
    assert_eq!(e.path(), Some(path), "{msg}");
    assert!(!msg.contains('\n'), "one line: {msg}");
    assert!(msg.starts_with("w.json: "), "{msg}");
    assert!(msg.contains(&format!("{path} = {value}")), "{msg}");
    assert!(msg.contains(allowed), "{msg}");
}

#[test]
fn empty_object_is_the_paper_world() {
    let w = parse_world("{}", "w.json").unwrap();
    assert_eq!(w.duration, 12.0);
    assert_eq!(w.dt, 0.001);
    assert_eq!(w.robot.d, 0.1);
    assert_eq!(w.robot.start, [1.0, -1.0, 0.5]);
    assert_eq!(w.name, "w");
}

#[test]
fn duration_must_be_positive() {
    check(r#"{"duration": -1}"#, "duration", "-1", "(0, 1e6]");
}

#[test]
fn dt_range() {
    check(r#"{"dt": 0.5}"#, "dt", "0.5", "[1e-6, 0.1]");
}

#[test]
fn too_many_steps() {
    check(
        r#"{"duration": 100000, "dt": 0.00001}"#,
        "duration",
        "100000",
        "1e8 steps",
    );
}

#[test]
fn control_every_zero() {
    check(
        r#"{"control_every": 0}"#,
        "control_every",
        "0",
        "[1, 10000]",
    );
}

#[test]
fn record_every_zero() {
    check(r#"{"record_every": 0}"#, "record_every", "0", "≥ 1");
}

#[test]
fn negative_offset() {
    check(r#"{"robot": {"d": -0.1}}"#, "robot.d", "-0.1", "[0, 10]");
}

#[test]
fn circle_speed_must_be_positive() {
    check(
        r#"{"reference": {"type": "circle", "v_d": 0}}"#,
        "reference.v_d",
        "0",
        "(0, 100]",
    );
}

#[test]
fn circle_needs_a_yaw_rate() {
    check(
        r#"{"reference": {"type": "circle", "w_d": 0}}"#,
        "reference.w_d",
        "0",
        "non-zero",
    );
}

#[test]
fn ramp_end_after_start() {
    check(
        r#"{"plant": {"type": "kinematic", "mu": {"type": "ramp", "start": 3, "end": 2, "to": 1}}}"#,
        "plant.mu.end",
        "2",
        "> start = 3",
    );
}

#[test]
fn sine_amplitude_non_negative() {
    check(
        r#"{"plant": {"type": "kinematic", "eta_w": {"type": "sine", "amplitude": -1, "omega": 1}}}"#,
        "plant.eta_w.amplitude",
        "-1",
        "≥ 0",
    );
}

#[test]
fn noise_bandwidth_positive() {
    check(
        r#"{"plant": {"type": "kinematic", "eta_v": {"type": "noise", "amplitude": 0.1, "bandwidth": 0}}}"#,
        "plant.eta_v.bandwidth",
        "0",
        "> 0",
    );
}

#[test]
fn empty_sum() {
    check(
        r#"{"plant": {"type": "kinematic", "mu": {"type": "sum", "terms": []}}}"#,
        "plant.mu.terms",
        "[]",
        "at least one",
    );
}

#[test]
fn nested_sum_path() {
    check(
        r#"{"plant": {"type": "kinematic", "mu": {"type": "sum", "terms": [{"type": "constant", "value": 1}, {"type": "step", "time": -2, "after": 1}]}}}"#,
        "plant.mu.terms[1].time",
        "-2",
        "≥ 0",
    );
}

#[test]
fn observer_power_above_one() {
    check(
        r#"{"observer": {"type": "predefined_time", "p": 1.0}}"#,
        "observer.p",
        "1",
        "p > 1",
    );
}

#[test]
fn observer_gain_positive() {
    check(
        r#"{"observer": {"type": "predefined_time", "k03": 0}}"#,
        "observer.k03",
        "0",
        "> 0",
    );
}

#[test]
fn observer_predefined_time_positive() {
    check(
        r#"{"observer": {"type": "predefined_time", "t_c01": -0.1}}"#,
        "observer.t_c01",
        "-0.1",
        "> 0",
    );
}

#[test]
fn observer_bound_non_negative() {
    check(
        r#"{"observer": {"type": "predefined_time", "eps13": -2}}"#,
        "observer.eps13",
        "-2",
        "≥ 0",
    );
}

#[test]
fn eso_bandwidth_stable_for_the_period() {
    check(
        r#"{"observer": {"type": "eso", "omega_o": 2000}}"#,
        "observer.omega_o",
        "2000",
        "stable discrete ESO",
    );
}

#[test]
fn controller_predefined_time_positive() {
    check(
        r#"{"controller": {"type": "paper", "t_c04": 0}}"#,
        "controller.t_c04",
        "0",
        "> 0",
    );
}

#[test]
fn controller_w_min_positive() {
    check(
        r#"{"controller": {"type": "paper", "w_min": 0}}"#,
        "controller.w_min",
        "0",
        "> 0",
    );
}

#[test]
fn point_law_needs_an_offset() {
    check(
        r#"{"robot": {"d": 0}, "controller": {"type": "point"}}"#,
        "robot.d",
        "0",
        "point-tracking",
    );
}

#[test]
fn kanayama_gains_non_negative() {
    check(
        r#"{"controller": {"type": "kanayama", "k_y": -1}}"#,
        "controller.k_y",
        "-1",
        "≥ 0",
    );
}

#[test]
fn metrics_tolerance_positive() {
    check(
        r#"{"metrics": {"tol_y_e": 0}}"#,
        "metrics.tol_y_e",
        "0",
        "> 0",
    );
}

#[test]
fn tail_start_within_duration() {
    check(
        r#"{"duration": 5, "metrics": {"tail_start": 7}}"#,
        "metrics.tail_start",
        "7",
        "[0, duration = 5]",
    );
}

#[test]
fn unknown_field_names_its_path() {
    let e = err(r#"{"robot": {"d": 0.1, "mass": 3}}"#);
    let msg = e.to_string();
    assert!(matches!(e, WorldError::Parse { .. }), "{msg}");
    assert!(
        msg.contains("robot") && msg.contains("unknown field `mass`"),
        "{msg}"
    );
}

#[test]
fn wrong_type_names_its_path() {
    let e = err(r#"{"robot": {"start": {"x": "one"}}}"#);
    let msg = e.to_string();
    assert_eq!(e.path(), Some("robot.start.x"), "{msg}");
    assert!(msg.contains("invalid type"), "{msg}");
}

#[test]
fn unknown_variant_is_refused() {
    let msg = err(r#"{"controller": {"type": "pid"}}"#).to_string();
    assert!(msg.contains("controller") && msg.contains("pid"), "{msg}");
}

#[test]
fn not_json_is_refused() {
    let msg = err("{ duration: 3 ").to_string();
    assert!(
        msg.starts_with("w.json: ") && msg.contains("line 1"),
        "{msg}"
    );
}

#[test]
fn non_finite_start_is_refused() {
    // JSON has no NaN literal; a huge number overflows to an error, not to ∞
    let e = parse_world(r#"{"robot": {"start": {"x": 1e999}}}"#, "w.json");
    assert!(e.is_err());
}
