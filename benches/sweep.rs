//! Sweep throughput: a fixed sweep of 8 short physics runs (the dry circle,
//! 1 s at dt = 1 ms, friction 0.2…0.9) executed on a local rayon pool of 1 and
//! of 2 threads, side by side in one run. Each iteration runs the 8 runs
//! (parse + validate + build + run + summarize, [`skidpad::sweep::execute`])
//! and builds the table; no files are written, so this is the compute part of
//! `skidpad sweep`, not its I/O.
//!
//! How to read it: `sweep_runs/threads/N` reports runs/s and `sweep_steps/threads/N`
//! plant steps/s (criterion `Throughput::Elements`), for the same work. The
//! 2-thread/1-thread ratio of the throughputs is the parallel speedup; on an
//! idle 2-core machine it should approach 2 (runs are independent; the only
//! shared work is the final table).
//!
//! History (shared 2-core machine, `cargo bench --bench sweep`; 8 runs × 1000
//! steps per iteration; other jobs were running, load average 2.5–3.9):
//! - first version, run 1: 1 thread 94.8 ms (84.3 runs/s, 90.4k steps/s);
//!   2 threads 47.9 ms (167 runs/s) → ratio 1.98 for `sweep_runs`, while
//!   `sweep_steps` measured 1.00 (88.4 ms each) as another job took a core.
//! - run 2: 1 thread 89.4 ms (89.4 runs/s, 90.6k steps/s); 2 threads
//!   78.4 ms (102 runs/s, ratio 1.14) and 49.5 ms (161.5k steps/s, ratio 1.78).
//!   On a machine with a free second core expect ≈ 1.9–2.0; below that, the
//!   other core was busy. One 12 s physics run of `worlds/sweeps/friction.json`
//!   costs ≈ 0.11 s (12 000 steps at ≈ 90k steps/s, summarize included).
//! - quiet machine (load < 1.3), two `cargo bench` runs: sweep_runs 99.5 → 181.7
//!   runs/s (1.83×) and 87.2 → 172.7 runs/s (1.98×); sweep_steps 99.0k → 175.1k
//!   steps/s (1.77×) and 96.6k → 169k steps/s (1.75×). Same work in both groups:
//!   the spread of the ratio (1.75–1.98) is this host's noise.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rayon::prelude::*;
use serde_json::json;
use skidpad::sweep::{
    Plan, PlannedRun, RunRecord, Shard, Sweep, SweepTable, TableHead, execute, load_world_value,
    parse_spec,
};
use std::hint::black_box;

fn plan() -> Plan {
    let (world, _) = load_world_value("physics-circle-dry", None).expect("built in");
    Sweep::new("bench", world)
        .set("duration", json!(1.0))
        .vary(
            "plant.ground.friction",
            parse_spec("0.2..0.9x8").expect("valid"),
        )
        .plan()
        .expect("plans")
}

fn run_all(plan: &Plan, runs: &[PlannedRun], pool: &rayon::ThreadPool) -> SweepTable {
    let records: Vec<RunRecord> = pool.install(|| runs.par_iter().map(execute).collect());
    let head = TableHead {
        name: plan.name.clone(),
        fingerprint: plan.fingerprint.clone(),
        shard: Shard::ALL,
        runs_total: plan.total,
        parameters: plan.parameters(),
        variants: plan.variant_names(),
        seed: plan.seed,
        thresholds: plan.thresholds.clone(),
    };
    SweepTable::build(head, records)
}

fn benches(c: &mut Criterion) {
    let plan = plan();
    let runs: Vec<PlannedRun> = (0..plan.total).map(|i| plan.run(i)).collect();
    let pools: Vec<(usize, rayon::ThreadPool)> = [1, 2]
        .into_iter()
        .map(|n| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .expect("pool");
            (n, pool)
        })
        .collect();
    let check = run_all(&plan, &runs, &pools[0].1);
    let steps: u64 = check
        .rows
        .iter()
        .map(|r| {
            let m = r.metrics.as_ref().expect("bench runs run");
            assert!(m.completed, "bench run {} stopped: {:?}", r.run, r.error);
            m.steps as u64
        })
        .sum();
    for (group, elements) in [("sweep_runs", runs.len() as u64), ("sweep_steps", steps)] {
        let mut g = c.benchmark_group(group);
        g.sample_size(10);
        g.throughput(Throughput::Elements(elements));
        for (n, pool) in &pools {
            g.bench_function(format!("threads/{n}"), |b| {
                b.iter(|| black_box(run_all(&plan, &runs, pool)))
            });
        }
        g.finish();
    }
}

criterion_group!(sweep, benches);
criterion_main!(sweep);
