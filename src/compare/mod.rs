//! `skidpad compare`: a world's closed loop on both plants, side by side, and
//! how well eq. (6) predicts the physics.
//!
//! Stages, in order ([`compare_world`]):
//! 1. **twin** — the same scenario on the other plant ([`twin::pair`]): a
//!    physics world gets the kinematic model with zero slip (the model the
//!    controller was designed on); a kinematic world gets the default rapier
//!    robot on ground of friction 1;
//! 2. **run** — both closed loops, every step recorded;
//! 3. **score** — both runs through [`summarize`]; the key metrics side by
//!    side with their differences ([`MetricRow`]);
//! 4. **diverge** — distance between the two runs' P and their heading
//!    difference over time ([`divergence`]);
//! 5. **mismatch** — the physics run's recorded slip and commands replayed
//!    open loop into the kinematic plant from the physics pose at window
//!    starts through the run; the drift at the window ends measures what
//!    eq. (6) leaves out ([`replay`]); the same replay of the kinematic run
//!    checks the machinery (it must give its poses back).
//!
//! Exporters ([`report`]) turn the result into a table, JSON, CSV and SVG.

pub mod divergence;
pub mod replay;
pub mod report;
pub mod twin;

use serde::Serialize;

pub use divergence::{DivergenceStats, FirstExceeds, SignalStats};
pub use replay::{DriftStats, Recording, SlipConvention, WindowDrift, WindowStats, mismatch};
pub use report::{comparison_csv, comparison_json, comparison_table, plots, write_all};
pub use twin::{Source, TWIN_FRICTION, pair};

use crate::output::OutputError;
use crate::output::plot::PlotError;
use crate::plant::{Command, PlantError};
use crate::sim::metrics::Outcome;
use crate::sim::{RunOutput, SimError, Summary, Trace, run_world, summarize};
use crate::world::World;

/// Why a comparison could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CompareError {
    /// One of the two worlds cannot run (e.g. its controller refuses the reference).
    #[error("world {world} cannot run on the {plant} plant")]
    Sim {
        /// Name of the world.
        world: String,
        /// `physics` or `kinematic`.
        plant: &'static str,
        /// Why.
        #[source]
        source: SimError,
    },
    /// A trace lacks a standard column.
    #[error("the {run} trace has no column `{column}`")]
    MissingColumn {
        /// `physics` or `kinematic`.
        run: String,
        /// The column.
        column: String,
    },
    /// A trace's rows are not evenly spaced in time.
    #[error(
        "the {run} trace is not evenly sampled: row {row} is {spacing} s after the previous, expected {expected} s"
    )]
    NonUniform {
        /// `physics` or `kinematic`.
        run: String,
        /// The row.
        row: usize,
        /// Its spacing, s.
        spacing: f64,
        /// The first row spacing, s.
        expected: f64,
    },
    /// A replay diverged.
    #[error("the replay of the window starting at t = {t:.3} s diverged")]
    Replay {
        /// Window start, s.
        t: f64,
        /// The plant's error.
        #[source]
        source: PlantError,
    },
    /// An option is out of range.
    #[error("compare option {name} = {value} is out of range: {allowed}")]
    Options {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Settings of a comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompareOptions {
    /// Lengths of the mismatch replay windows, s (default 0.1, 1, 5).
    pub windows: Vec<f64>,
    /// Spacing of the window starts, s (default 0.1; the first at t = 0).
    pub window_spacing: f64,
    /// Distances whose first crossing by the divergence is reported, m
    /// (default 0.05, 0.5).
    pub thresholds: Vec<f64>,
}

impl Default for CompareOptions {
    fn default() -> Self {
        Self {
            windows: vec![0.1, 1.0, 5.0],
            window_spacing: 0.1,
            thresholds: vec![0.05, 0.5],
        }
    }
}

impl CompareOptions {
    fn validate(&self) -> Result<(), CompareError> {
        let bad = |name, value, allowed| {
            Err(CompareError::Options {
                name,
                value,
                allowed,
            })
        };
        for &w in &self.windows {
            if !(w > 0.0 && w.is_finite()) {
                return bad("windows", w, "each window length must be > 0 s and finite");
            }
        }
        if !(self.window_spacing > 0.0 && self.window_spacing.is_finite()) {
            return bad(
                "window_spacing",
                self.window_spacing,
                "must be > 0 s and finite",
            );
        }
        for &t in &self.thresholds {
            if !(t >= 0.0 && t.is_finite()) {
                return bad("thresholds", t, "each threshold must be ≥ 0 m and finite");
            }
        }
        Ok(())
    }
}

/// One closed loop of a comparison.
#[derive(Clone, Debug)]
pub struct Run {
    /// The world it ran (record_every forced to 1).
    pub world: World,
    /// Its trace.
    pub output: RunOutput,
    /// Its score.
    pub summary: Summary,
}

/// One metric of [`summarize`] on both plants.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricRow {
    /// Name, as in `summary.json` (e.g. `x_e.rms`).
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// On the physics plant (`None`: never settled, or no sample in the tail).
    pub physics: Option<f64>,
    /// On the kinematic plant.
    pub kinematic: Option<f64>,
    /// `physics − kinematic`.
    pub difference: Option<f64>,
}

/// The mismatch test.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mismatch {
    /// How the physics run's slip is read ([`SlipConvention`]).
    pub convention: SlipConvention,
    /// Interpolation of the slip between steps.
    pub interpolation: crate::signal::Interpolation,
    /// Spacing of the window starts, s.
    pub window_spacing: f64,
    /// Per window length.
    pub windows: Vec<WindowStats>,
    /// The same replay of the kinematic run into the kinematic plant.
    pub self_check: SelfCheck,
}

/// The replay of the kinematic run's own slip and commands: its drift is the
/// error of the replay machinery alone.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SelfCheck {
    /// Windows replayed (all lengths).
    pub windows: usize,
    /// Largest position drift, m.
    pub position_max: f64,
    /// Largest heading drift, rad.
    pub heading_max: f64,
}

/// Outcomes of both runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outcomes {
    /// The physics run.
    pub physics: Outcome,
    /// The kinematic run.
    pub kinematic: Outcome,
}

/// Everything `compare.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// skidpad version that produced it.
    pub skidpad_version: &'static str,
    /// The world given.
    pub world: String,
    /// Which plant the world file asked for.
    pub source: Source,
    /// Name of the physics world.
    pub physics_world: String,
    /// Name of the kinematic world.
    pub kinematic_world: String,
    /// Simulated time, s.
    pub duration: f64,
    /// Plant step, s.
    pub dt: f64,
    /// How each run ended.
    pub outcome: Outcomes,
    /// Key metrics of both summaries.
    pub metrics: Vec<MetricRow>,
    /// Divergence of the two runs.
    pub divergence: DivergenceStats,
    /// Model-mismatch replay.
    pub mismatch: Mismatch,
    /// The options used.
    pub options: CompareOptions,
}

/// A finished comparison.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The physics run.
    pub physics: Run,
    /// The kinematic run.
    pub kinematic: Run,
    /// The scores.
    pub report: Report,
    /// Time series of `compare.csv`: `t`, both poses, the reference position,
    /// distance and heading difference.
    pub series: Trace,
}

impl Comparison {
    /// Whether either run stopped before its end.
    pub fn stopped(&self) -> bool {
        self.physics.output.stopped.is_some() || self.kinematic.output.stopped.is_some()
    }
}

/// Columns of [`Comparison::series`].
pub const SERIES_COLUMNS: [&str; 11] = [
    "t",
    "x_physics",
    "y_physics",
    "theta_physics",
    "x_kinematic",
    "y_kinematic",
    "theta_kinematic",
    "x_d",
    "y_d",
    "distance",
    "heading_difference",
];

fn run_one(world: World, plant: &'static str) -> Result<Run, CompareError> {
    let output = run_world(&world).map_err(|source| CompareError::Sim {
        world: world.name.clone(),
        plant,
        source,
    })?;
    let summary = summarize(&world, &output);
    Ok(Run {
        world,
        output,
        summary,
    })
}

fn recording(run: &Run, name: &str) -> Result<Recording, CompareError> {
    let [v, w] = run.world.robot.start_velocity;
    Recording::from_trace(
        &run.output.trace,
        run.world.robot.d,
        SlipConvention::of(&run.world.plant),
        Command { v, w },
        name,
    )
}

/// Runs a world and its twin and compares them (module docs).
///
/// # Errors
/// [`CompareError::Options`] for bad options, [`CompareError::Sim`] if a world
/// cannot run, [`CompareError::Replay`] if a replay diverges.
pub fn compare_world(world: &World, options: &CompareOptions) -> Result<Comparison, CompareError> {
    options.validate()?;
    let (physics_world, kinematic_world, source) = pair(world);
    let (physics, kinematic) = rayon::join(
        || run_one(physics_world, "physics"),
        || run_one(kinematic_world, "kinematic"),
    );
    let (physics, kinematic) = (physics?, kinematic?);

    let metrics = metric_rows(&physics.summary, &kinematic.summary);

    let p_rec = recording(&physics, "physics")?;
    let k_rec = recording(&kinematic, "kinematic")?;
    let n = p_rec.len().min(k_rec.len());
    let t = &p_rec.t[..n];
    let (distance, heading) = divergence::series(t, &p_rec.pose, &k_rec.pose);
    let divergence = divergence::divergence(t, &distance, &heading, &options.thresholds);

    let (windows, self_windows) = rayon::join(
        || mismatch(&p_rec, &options.windows, options.window_spacing),
        || mismatch(&k_rec, &options.windows, options.window_spacing),
    );
    let (windows, self_windows) = (windows?, self_windows?);
    let mut self_check = SelfCheck {
        windows: 0,
        position_max: 0.0,
        heading_max: 0.0,
    };
    for w in self_windows.iter().flat_map(|s| &s.windows) {
        self_check.windows += 1;
        self_check.position_max = self_check.position_max.max(w.position);
        self_check.heading_max = self_check.heading_max.max(w.heading);
    }

    let mut series = Trace::new(SERIES_COLUMNS.iter().map(|s| s.to_string()).collect(), n);
    let x_d = physics.output.trace.column("x_d").unwrap_or_default();
    let y_d = physics.output.trace.column("y_d").unwrap_or_default();
    for i in 0..n {
        let (p, k) = (p_rec.pose[i], k_rec.pose[i]);
        series.push_row(&[
            t[i],
            p[0],
            p[1],
            p[2],
            k[0],
            k[1],
            k[2],
            x_d.get(i).copied().unwrap_or(f64::NAN),
            y_d.get(i).copied().unwrap_or(f64::NAN),
            distance[i],
            heading[i],
        ]);
    }

    let report = Report {
        skidpad_version: env!("CARGO_PKG_VERSION"),
        world: world.name.clone(),
        source,
        physics_world: physics.world.name.clone(),
        kinematic_world: kinematic.world.name.clone(),
        duration: world.duration,
        dt: world.dt,
        outcome: Outcomes {
            physics: physics.summary.outcome.clone(),
            kinematic: kinematic.summary.outcome.clone(),
        },
        metrics,
        divergence,
        mismatch: Mismatch {
            convention: p_rec.convention,
            interpolation: crate::signal::Interpolation::Cubic,
            window_spacing: options.window_spacing,
            windows,
            self_check,
        },
        options: options.clone(),
    };
    Ok(Comparison {
        physics,
        kinematic,
        report,
        series,
    })
}

/// The key metrics of two summaries, physics first (names as in `summary.json`).
pub fn metric_rows(physics: &Summary, kinematic: &Summary) -> Vec<MetricRow> {
    type Get = fn(&Summary) -> Option<f64>;
    let rows: [(&'static str, &'static str, Get); 24] = [
        ("x_e.rms", "m", |s| Some(s.errors.x_e.rms)),
        ("x_e.max_abs", "m", |s| Some(s.errors.x_e.max_abs)),
        ("x_e.tail_mean", "m", |s| Some(s.errors.x_e.tail_mean)),
        ("x_e.tail_max_abs", "m", |s| Some(s.errors.x_e.tail_max_abs)),
        ("x_e.settling_time", "s", |s| s.errors.x_e.settling_time),
        ("y_e.rms", "m", |s| Some(s.errors.y_e.rms)),
        ("y_e.max_abs", "m", |s| Some(s.errors.y_e.max_abs)),
        ("y_e.tail_mean", "m", |s| Some(s.errors.y_e.tail_mean)),
        ("y_e.tail_max_abs", "m", |s| Some(s.errors.y_e.tail_max_abs)),
        ("y_e.settling_time", "s", |s| s.errors.y_e.settling_time),
        ("theta_e.rms", "rad", |s| Some(s.errors.theta_e.rms)),
        ("theta_e.max_abs", "rad", |s| Some(s.errors.theta_e.max_abs)),
        ("theta_e.tail_mean", "rad", |s| {
            Some(s.errors.theta_e.tail_mean)
        }),
        ("theta_e.tail_max_abs", "rad", |s| {
            Some(s.errors.theta_e.tail_max_abs)
        }),
        ("theta_e.settling_time", "s", |s| {
            s.errors.theta_e.settling_time
        }),
        ("estimation.eta_v.rms", "m/s", |s| {
            Some(s.estimation.eta_v.rms)
        }),
        ("estimation.eta_w.rms", "rad/s", |s| {
            Some(s.estimation.eta_w.rms)
        }),
        ("estimation.mu.rms", "m/s", |s| Some(s.estimation.mu.rms)),
        ("control.rms_v", "m/s", |s| Some(s.control.rms_v)),
        ("control.rms_w", "rad/s", |s| Some(s.control.rms_w)),
        ("control.max_v", "m/s", |s| Some(s.control.max_v)),
        ("control.max_w", "rad/s", |s| Some(s.control.max_w)),
        ("control.tv_v", "m/s", |s| Some(s.control.tv_v)),
        ("control.tv_w", "rad/s", |s| Some(s.control.tv_w)),
    ];
    rows.iter()
        .map(|(name, unit, get)| {
            // NaN (e.g. a tail that starts after the run) becomes "none"
            let (p, k) = (
                get(physics).filter(|v| !v.is_nan()),
                get(kinematic).filter(|v| !v.is_nan()),
            );
            MetricRow {
                name,
                unit,
                physics: p,
                kinematic: k,
                difference: p.zip(k).map(|(p, k)| p - k),
            }
        })
        .collect()
}
