//! How far apart the two closed loops drive P: distance and heading
//! difference over time.

use serde::Serialize;

use crate::math::wrap_angle;

/// Statistics of one divergence signal over the common time span.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SignalStats {
    /// Largest `|value|`.
    pub max: f64,
    /// Time of the largest, s.
    pub max_at: f64,
    /// Root mean square.
    pub rms: f64,
    /// Value at the last common instant (signed for the heading).
    pub end: f64,
}

/// When the distance first exceeds a threshold.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FirstExceeds {
    /// Threshold, m.
    pub threshold: f64,
    /// First time the distance is above it, s; `None` if never.
    pub t: Option<f64>,
}

/// Divergence of the physics run from the kinematic run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DivergenceStats {
    /// Rows both runs have (the shorter run's, if one stopped early).
    pub rows: usize,
    /// Distance between the two P positions, m.
    pub position: Option<SignalStats>,
    /// `wrap(θ_physics − θ_kinematic)`, rad.
    pub heading: Option<SignalStats>,
    /// First time the distance exceeds each threshold.
    pub first_exceeds: Vec<FirstExceeds>,
}

/// Distance and heading difference per row of two pose series sampled at the
/// same times (`t`, then `(x, y, θ)` of each run), over their common rows.
pub fn series(t: &[f64], a: &[[f64; 3]], b: &[[f64; 3]]) -> (Vec<f64>, Vec<f64>) {
    let n = t.len().min(a.len()).min(b.len());
    (0..n)
        .map(|i| {
            (
                (a[i][0] - b[i][0]).hypot(a[i][1] - b[i][1]),
                wrap_angle(a[i][2] - b[i][2]),
            )
        })
        .unzip()
}

fn stats(t: &[f64], v: &[f64]) -> Option<SignalStats> {
    if v.is_empty() {
        return None;
    }
    let (mut max, mut max_at, mut sq) = (0.0f64, t[0], 0.0);
    for (ti, vi) in t.iter().zip(v) {
        let a = vi.abs();
        if a > max || (a.is_nan() && !max.is_nan()) {
            max = a;
            max_at = *ti;
        }
        sq += vi * vi;
    }
    Some(SignalStats {
        max,
        max_at,
        rms: (sq / v.len() as f64).sqrt(),
        end: v[v.len() - 1],
    })
}

/// Scores the divergence series of [`series`].
pub fn divergence(
    t: &[f64],
    distance: &[f64],
    heading: &[f64],
    thresholds: &[f64],
) -> DivergenceStats {
    let n = t.len().min(distance.len()).min(heading.len());
    let (t, distance, heading) = (&t[..n], &distance[..n], &heading[..n]);
    DivergenceStats {
        rows: n,
        position: stats(t, distance),
        heading: stats(t, heading),
        first_exceeds: thresholds
            .iter()
            .map(|&threshold| FirstExceeds {
                threshold,
                t: t.iter()
                    .zip(distance)
                    .find(|(_, d)| d.is_nan() || **d > threshold)
                    .map(|(ti, _)| *ti),
            })
            .collect(),
    }
}
