//! Benchmarks of the kinematic closed loop (issue: kinematic closed loop).
//!
//! - `kinematic/closed_loop_step`: one tick of the loop on the paper world
//!   (kinematic plant RK4 + three predefined-time observer channels + the
//!   paper's controller), nothing recorded. One iteration = one plant step.
//! - `kinematic/paper_world_silent`: the whole 12 s paper world at 1 ms
//!   (12 000 steps), built and run without output.
//! - `kinematic/paper_world_recorded`: the same run recording every step in memory.
//! - `kinematic/trace_csv_bytes`: formatting that trace as CSV bytes.
//! - `kinematic/paper_world_trace`: the recorded run, then the whole trace
//!   written as CSV to a file (atomic write): the full cost of `run` output.
//!
//! History (shared 2-core machine, `cargo bench --bench kinematic`):
//! - first version: closed_loop_step 255 ns, paper_world_silent 3.24 ms,
//!   paper_world_trace 42.6 ms (13×, Display formatting and fsync).
//! - disturbances cached per step, Ryū formatting, no fsync: closed_loop_step
//!   188 ns, paper_world_silent 2.46 ms, paper_world_recorded 3.31 ms,
//!   trace_csv_bytes 8.00 ms, paper_world_trace 18.95 ms (7.7× silent).
//! - with the disturbance layer (one quiet run): 218 ns (4.6 M steps/s),
//!   2.87 ms, 3.77 ms, 8.89 ms, 20.7 ms (7.2× silent).

use criterion::{Criterion, criterion_group, criterion_main};
use skidpad::output::{trace_csv, write_atomic};
use skidpad::sim::{Simulation, Tick};
use skidpad::world::{builtin, parse_world};
use std::hint::black_box;

fn paper_world(duration: Option<f64>) -> skidpad::world::World {
    let text = builtin::find("paper-fig7").expect("built in");
    let mut v: serde_json::Value = serde_json::from_str(text).expect("json");
    if let Some(d) = duration {
        v["duration"] = serde_json::json!(d);
    }
    parse_world(&v.to_string(), "paper-fig7").expect("valid")
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("kinematic");
    // a horizon long enough never to end during the measurement
    let long = paper_world(Some(1e5));
    let mut sim = Simulation::new(&long).expect("runs");
    g.bench_function("closed_loop_step", |b| {
        b.iter(|| {
            let t = sim.tick(None);
            debug_assert_eq!(t, Tick::Running);
            black_box(t)
        })
    });
    let w = paper_world(None);
    g.bench_function("paper_world_silent", |b| {
        b.iter(|| black_box(Simulation::new(&w).expect("runs").run_silent()))
    });
    g.bench_function("paper_world_recorded", |b| {
        b.iter(|| black_box(Simulation::new(&w).expect("runs").run()))
    });
    let out = Simulation::new(&w).expect("runs").run();
    g.bench_function("trace_csv_bytes", |b| {
        b.iter(|| black_box(trace_csv(&out.trace)))
    });
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("trace.csv");
    g.bench_function("paper_world_trace", |b| {
        b.iter(|| {
            let out = Simulation::new(&w).expect("runs").run();
            write_atomic(&path, &trace_csv(&out.trace)).expect("written");
        })
    });
    g.finish();
}

criterion_group! {
    name = kinematic;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(4));
    targets = benches
}
criterion_main!(kinematic);
