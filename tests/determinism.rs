//! Determinism as a contract: the same world and seed give the same bytes.

use skidpad::output::trace_csv;
use skidpad::sim::run_world;
use skidpad::world::parse_world;

#[test]
fn same_world_same_seed_same_bytes_and_other_seed_other_noise() {
    let text = |seed: u64| {
        format!(
            r#"{{"seed": {seed}, "duration": 3,
               "plant": {{"type": "kinematic", "mu": {{"type": "sum", "terms": [{{"type": "constant", "value": 1}}, {{"type": "noise", "amplitude": 0.3, "bandwidth": 5}}]}}}}}}"#
        )
    };
    let run = |seed| {
        trace_csv(
            &run_world(&parse_world(&text(seed), "n.json").unwrap())
                .unwrap()
                .trace,
        )
    };
    let (a, b, c) = (run(7), run(7), run(8));
    assert!(a == b, "two runs of one world differ");
    assert!(a != c, "the seed must change the noise");
}

#[test]
fn trace_csv_reads_back_exactly() {
    let w = parse_world(r#"{"duration": 0.5}"#, "w.json").unwrap();
    let out = run_world(&w).unwrap();
    let bytes = trace_csv(&out.trace);
    let mut rd = csv::Reader::from_reader(bytes.as_slice());
    for (i, rec) in rd.records().enumerate() {
        let rec = rec.unwrap();
        for (j, f) in rec.iter().enumerate() {
            let v: f64 = f.parse().unwrap();
            let orig = out.trace.row(i)[j];
            assert!(
                v == orig || (v.is_nan() && orig.is_nan()),
                "row {i} col {j}"
            );
        }
    }
}
