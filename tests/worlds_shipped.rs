//! The shipped worlds: every file validates, built-ins match the files, the
//! schema file is current, and no input panics the parser.

use proptest::prelude::*;
use skidpad::world::{builtin, parse_world, schema_json};

fn world_files() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_world_file_validates_and_is_built_in() {
    let files = world_files();
    assert!(files.len() >= 7);
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let w = parse_world(&text, &f.display().to_string()).unwrap_or_else(|e| panic!("{e}"));
        let stem = f.file_stem().unwrap().to_str().unwrap();
        assert_eq!(w.name, stem, "a world's name is its file stem");
        assert_eq!(
            builtin::find(stem),
            Some(text.as_str()),
            "{stem} must be built in, byte for byte"
        );
    }
    assert_eq!(
        builtin::BUILTIN.len(),
        files.len(),
        "every built-in world is a file of worlds/"
    );
    assert!(builtin::find(builtin::DEFAULT_WORLD).is_some());
}

#[test]
fn schema_file_is_current() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/schema/world.schema.json");
    let on_disk = std::fs::read_to_string(path).unwrap();
    assert_eq!(
        on_disk.trim_end(),
        schema_json().trim_end(),
        "run `skidpad schema > worlds/schema/world.schema.json`"
    );
    let v: serde_json::Value = serde_json::from_str(&on_disk).unwrap();
    assert!(v["properties"]["controller"].is_object());
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>()
            .prop_filter("finite", |x| x.is_finite())
            .prop_map(|x| format!("{x:e}")),
        (-5i64..5).prop_map(|x| x.to_string()),
        Just("0".to_string()),
        Just("-0.0".to_string()),
        Just("1e308".to_string()),
        Just("\"x\"".to_string()),
        Just("null".to_string()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// Random values in every numeric slot: parse and validate return Ok or a
    /// clear error, and a valid world runs a short horizon without panicking.
    #[test]
    fn random_values_never_panic(vals in proptest::collection::vec(number(), 12)) {
        let text = format!(
            r#"{{"duration": 0.05, "dt": {}, "control_every": 2, "robot": {{"d": {}, "start": {{"x": {}, "theta": {}}}}},
                "reference": {{"type": "circle", "v_d": {}, "w_d": {}}},
                "plant": {{"type": "kinematic", "mu": {{"type": "sine", "amplitude": {}, "omega": {}}}}},
                "observer": {{"type": "predefined_time", "k01": {}, "p": {}, "t_c01": {}}},
                "controller": {{"type": "paper", "t_c03": {}}}}}"#,
            vals[0], vals[1], vals[2], vals[3], vals[4], vals[5], vals[6], vals[7], vals[8], vals[9], vals[10], vals[11]
        );
        match parse_world(&text, "fuzz.json") {
            Ok(w) => {
                if w.steps() <= 200_000 {
                    if let Ok(sim) = skidpad::sim::Simulation::new(&w) {
                        let out = sim.run();
                        prop_assert!(!out.trace.is_empty());
                    }
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty() && !e.to_string().contains('\n')),
        }
    }
}
