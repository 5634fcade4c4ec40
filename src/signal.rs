//! Time signals for the kinematic plant's disturbances `η_v(t), η_w(t), μ(t)`
//! and for reference profiles `v_d(t), w_d(t)`. Each signal gives its value and
//! its time derivative, so Assumption 1's bounds can be checked (MATH.md §10).

use crate::rng::Rng;

/// Number of sinusoids that make up a [`Signal::Noise`].
pub const NOISE_COMPONENTS: usize = 8;

/// A resolved scalar signal of time.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Signal {
    /// `value`.
    Constant { value: f64 },
    /// `offset + amplitude · sin(omega t + phase)`; `omega` in rad/s.
    Sine {
        amplitude: f64,
        omega: f64,
        phase: f64,
        offset: f64,
    },
    /// `offset + amplitude · cos(omega t + phase)`; `omega` in rad/s.
    Cosine {
        amplitude: f64,
        omega: f64,
        phase: f64,
        offset: f64,
    },
    /// `before` for `t < time`, `after` from `time` on (derivative 0 off the jump).
    Step { time: f64, before: f64, after: f64 },
    /// `from` until `start`, linear to `to` at `end`, `to` afterwards.
    Ramp {
        start: f64,
        end: f64,
        from: f64,
        to: f64,
    },
    /// Sum of the terms.
    Sum { terms: Vec<Signal> },
    /// Bounded seeded noise: a sum of [`NOISE_COMPONENTS`] sinusoids with seeded
    /// frequencies in `[bandwidth/10, bandwidth]` rad/s and phases, scaled so
    /// `|value| ≤ amplitude` and `|derivative| ≤ amplitude · bandwidth` always.
    Noise {
        amplitude: f64,
        bandwidth: f64,
        seed: u64,
        #[serde(skip)]
        components: [(f64, f64); NOISE_COMPONENTS],
    },
}

impl Signal {
    /// A constant signal.
    pub fn constant(value: f64) -> Self {
        Signal::Constant { value }
    }

    /// Builds a noise signal, drawing its components from `seed`.
    pub fn noise(amplitude: f64, bandwidth: f64, seed: u64) -> Self {
        let mut rng = Rng::new(seed, 0x6e6f697365);
        let mut components = [(0.0, 0.0); NOISE_COMPONENTS];
        for c in &mut components {
            *c = (
                rng.range(0.1 * bandwidth, bandwidth),
                rng.range(0.0, std::f64::consts::TAU),
            );
        }
        Signal::Noise {
            amplitude,
            bandwidth,
            seed,
            components,
        }
    }

    /// Value at `t` (s).
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Signal::Constant { value } => *value,
            Signal::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => offset + amplitude * (omega * t + phase).sin(),
            Signal::Cosine {
                amplitude,
                omega,
                phase,
                offset,
            } => offset + amplitude * (omega * t + phase).cos(),
            Signal::Step {
                time,
                before,
                after,
            } => {
                if t < *time {
                    *before
                } else {
                    *after
                }
            }
            Signal::Ramp {
                start,
                end,
                from,
                to,
            } => {
                if t <= *start {
                    *from
                } else if t >= *end {
                    *to
                } else {
                    from + (to - from) * (t - start) / (end - start)
                }
            }
            Signal::Sum { terms } => terms.iter().map(|s| s.value(t)).sum(),
            Signal::Noise {
                amplitude,
                components,
                ..
            } => {
                let a = amplitude / NOISE_COMPONENTS as f64;
                components
                    .iter()
                    .map(|(w, ph)| a * (w * t + ph).sin())
                    .sum()
            }
        }
    }

    /// Time derivative at `t` (1/s of the value's unit). Zero at a step's jump
    /// (the derivative is a Dirac there; [`Signal::derivative_bound`] reports it).
    pub fn derivative(&self, t: f64) -> f64 {
        match self {
            Signal::Constant { .. } | Signal::Step { .. } => 0.0,
            Signal::Sine {
                amplitude,
                omega,
                phase,
                ..
            } => amplitude * omega * (omega * t + phase).cos(),
            Signal::Cosine {
                amplitude,
                omega,
                phase,
                ..
            } => -amplitude * omega * (omega * t + phase).sin(),
            Signal::Ramp {
                start,
                end,
                from,
                to,
            } => {
                if t > *start && t < *end {
                    (to - from) / (end - start)
                } else {
                    0.0
                }
            }
            Signal::Sum { terms } => terms.iter().map(|s| s.derivative(t)).sum(),
            Signal::Noise {
                amplitude,
                components,
                ..
            } => {
                let a = amplitude / NOISE_COMPONENTS as f64;
                components
                    .iter()
                    .map(|(w, ph)| a * w * (w * t + ph).cos())
                    .sum()
            }
        }
    }

    /// Whether the signal jumps somewhere (a step): its derivative is then
    /// unbounded and Assumption 1 fails at the jump.
    pub fn has_jump(&self) -> bool {
        match self {
            Signal::Step { before, after, .. } => before != after,
            Signal::Sum { terms } => terms.iter().any(Signal::has_jump),
            _ => false,
        }
    }

    /// Whether the signal is identically zero.
    pub fn is_zero(&self) -> bool {
        match self {
            Signal::Constant { value } => *value == 0.0,
            Signal::Sum { terms } => terms.iter().all(Signal::is_zero),
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn central_difference(s: &Signal, t: f64) -> f64 {
        let h = 1e-6;
        (s.value(t + h) - s.value(t - h)) / (2.0 * h)
    }

    #[test]
    fn derivatives_match_central_differences() {
        let signals = vec![
            Signal::Sine {
                amplitude: 0.7,
                omega: 1.0,
                phase: 0.2,
                offset: 0.1,
            },
            Signal::Cosine {
                amplitude: 0.4,
                omega: 10.0,
                phase: 0.0,
                offset: 0.0,
            },
            Signal::Ramp {
                start: 1.0,
                end: 3.0,
                from: 0.5,
                to: -1.5,
            },
            Signal::noise(0.3, 5.0, 9),
            Signal::Sum {
                terms: vec![
                    Signal::constant(2.0),
                    Signal::Sine {
                        amplitude: 1.0,
                        omega: 2.0,
                        phase: 0.0,
                        offset: 0.0,
                    },
                ],
            },
        ];
        for s in &signals {
            for k in 0..40 {
                let t = 0.137 + 0.1 * k as f64;
                let (a, n) = (s.derivative(t), central_difference(s, t));
                assert!(
                    (a - n).abs() < 1e-5 * (1.0 + a.abs()),
                    "{s:?} at {t}: {a} vs {n}"
                );
            }
        }
    }

    #[test]
    fn step_switches_at_its_time() {
        let s = Signal::Step {
            time: 2.0,
            before: 1.0,
            after: 3.0,
        };
        assert_eq!(s.value(1.999), 1.0);
        assert_eq!(s.value(2.0), 3.0);
        assert!(s.has_jump());
    }

    #[test]
    fn noise_is_bounded_seeded_and_reproducible() {
        let a = Signal::noise(0.5, 4.0, 3);
        let b = Signal::noise(0.5, 4.0, 3);
        let c = Signal::noise(0.5, 4.0, 4);
        let mut differs = false;
        for k in 0..20_000 {
            let t = k as f64 * 0.001;
            assert!(a.value(t).abs() <= 0.5 + 1e-12);
            assert!(a.derivative(t).abs() <= 0.5 * 4.0 + 1e-12);
            assert_eq!(a.value(t), b.value(t));
            differs |= a.value(t) != c.value(t);
        }
        assert!(differs);
    }
}
