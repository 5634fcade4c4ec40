//! The predefined-time observers of Lemmas 3–5, in the corrected form of
//! MATH.md §6 (Errata E3, E4). One structure, [`PtChannel`], is applied to
//! three channels in cascade: η_w first (Lemma 3, `T_c01`), then μ (Lemma 4)
//! and η_v (Lemma 5) in parallel with `T_c02`, both using `η̂_w`.

use super::{Estimate, Observer, ObserverInput, channel_drifts};
use crate::math::{Discretization, PredefinedTime, implicit_reaching_step, sign};

/// Gains of one channel.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PtChannelGains {
    /// The predefined-time reaching term `Φ_Tc` (`k01, k02, p, T_c`).
    pub phi: PredefinedTime,
    /// Gain `k03 > 0` of the linear term in σ, 1/s.
    pub k03: f64,
    /// Bound `ε0 ≥ |δ|` of Assumption 1 (unit of the disturbance).
    pub eps0: f64,
    /// Bound `ε1 ≥ |δ̇|` of Assumption 1 (unit per second).
    pub eps1: f64,
}

/// One observer channel: measured `z` with `ż = a + δ`:
///
/// ```text
/// dẑ/dt = a + δ̂,  ẑ(0) = z(0)
/// e = z − ẑ,  ė = ż − (a + δ̂),  σ = ė + ½ e|e| + k03 e
/// dδ̂/dt = −(|e| + k03) δ̂ + Φ_Tc(σ) + (ε0 (|e| + k03) + ε1) sign(σ)
/// ```
#[derive(Clone, Debug)]
pub struct PtChannel {
    /// Gains.
    pub gains: PtChannelGains,
    /// How the switching part is discretised.
    pub discretization: Discretization,
    z_hat: f64,
    delta_hat: f64,
    started: bool,
    /// Last σ (before the update), for the trace.
    pub sigma: f64,
    /// Last `e = z − ẑ`, for the trace.
    pub e: f64,
    /// Last `dδ̂/dt`.
    pub delta_hat_dot: f64,
}

impl PtChannel {
    /// A channel with `δ̂(0) = 0`.
    pub fn new(gains: PtChannelGains, discretization: Discretization) -> Self {
        Self {
            gains,
            discretization,
            z_hat: 0.0,
            delta_hat: 0.0,
            started: false,
            sigma: 0.0,
            e: 0.0,
            delta_hat_dot: 0.0,
        }
    }

    /// Current `δ̂`.
    pub fn delta_hat(&self) -> f64 {
        self.delta_hat
    }

    /// One update over a period `h`: `z`, its measured rate `z_dot` and the
    /// known drift `a` (computed with the command applied over that period).
    /// Returns the new `δ̂`.
    pub fn update(&mut self, z: f64, z_dot: f64, a: f64, h: f64) -> f64 {
        if self.started {
            self.z_hat += h * (a + self.delta_hat);
        } else {
            self.z_hat = z;
            self.started = true;
        }
        let g = &self.gains;
        let e = z - self.z_hat;
        let e_dot = z_dot - (a + self.delta_hat);
        let sigma = e_dot + 0.5 * e * e.abs() + g.k03 * e;
        let damping = e.abs() + g.k03;
        let switching = g.eps0 * damping + g.eps1;
        let step = match self.discretization {
            Discretization::Explicit => {
                h * (-damping * self.delta_hat + g.phi.phi(sigma) + switching * sign(sigma))
            }
            Discretization::Implicit => {
                // σ falls one-for-one as δ̂ rises, so the reaching law
                // R(σ) = Φ_Tc(σ) + K sign σ is taken at the new σ⁺:
                // σ⁺ + h R(σ⁺) = σ + h (|e| + k03) δ̂, and δ̂⁺ − δ̂ = σ − σ⁺.
                let s = g.phi.scale();
                let target = sigma + h * damping * self.delta_hat;
                let sigma_next = implicit_reaching_step(
                    target,
                    h * s * g.phi.k01,
                    h * (s * g.phi.k02 + switching),
                    g.phi.p,
                );
                sigma - sigma_next
            }
        };
        self.delta_hat += step;
        self.delta_hat_dot = step / h;
        self.sigma = sigma;
        self.e = e;
        self.delta_hat
    }
}

/// The three-channel predefined-time observer (Lemmas 3–5).
#[derive(Clone, Debug)]
pub struct PtObserver {
    /// η_w channel on `θ_e` (Lemma 3).
    pub eta_w: PtChannel,
    /// μ channel on `y_e` (Lemma 4), `δ = −μ`.
    pub mu: PtChannel,
    /// η_v channel on `x_e` (Lemma 5).
    pub eta_v: PtChannel,
    /// Clip each reported estimate to its Assumption 1 bound `±ε0` (default
    /// false). A project extension for physical plants: there `η_v = v − u` and
    /// `η_w = w − θ̇` depend on the command itself, so compensating them closes
    /// a loop that winds up whenever traction saturates; Assumption 1 says a
    /// larger disturbance is outside the design anyway.
    pub clamp_to_bounds: bool,
}

impl PtObserver {
    /// Builds the cascade from each channel's gains.
    pub fn new(
        eta_w: PtChannelGains,
        mu: PtChannelGains,
        eta_v: PtChannelGains,
        how: Discretization,
    ) -> Self {
        Self {
            eta_w: PtChannel::new(eta_w, how),
            mu: PtChannel::new(mu, how),
            eta_v: PtChannel::new(eta_v, how),
            clamp_to_bounds: false,
        }
    }
}

impl Observer for PtObserver {
    fn name(&self) -> &'static str {
        "predefined_time"
    }

    fn update(&mut self, input: &ObserverInput) -> Estimate {
        let (h, e, r) = (input.h, input.errors, input.rates);
        let (_, _, a_theta) = channel_drifts(input, 0.0);
        let eta_w = self.eta_w.update(e.theta, r.theta, a_theta, h);
        let (a_x, a_y, _) = channel_drifts(input, eta_w);
        let minus_mu = self.mu.update(e.y, r.y, a_y, h);
        let eta_v = self.eta_v.update(e.x, r.x, a_x, h);
        let (eta_v, eta_w, minus_mu) = if self.clamp_to_bounds {
            let clip = |x: f64, c: &PtChannel| x.clamp(-c.gains.eps0, c.gains.eps0);
            (
                clip(eta_v, &self.eta_v),
                clip(eta_w, &self.eta_w),
                clip(minus_mu, &self.mu),
            )
        } else {
            (eta_v, eta_w, minus_mu)
        };
        Estimate {
            eta_v,
            eta_w,
            mu: -minus_mu,
            mu_dot: -self.mu.delta_hat_dot,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains(t_c: f64, eps0: f64, eps1: f64) -> PtChannelGains {
        PtChannelGains {
            phi: PredefinedTime::new(5.0, 2.0, 2.0, t_c),
            k03: 20.0,
            eps0,
            eps1,
        }
    }

    /// A scalar channel `ż = a + δ(t)` integrated exactly; the estimate must
    /// settle on δ within `T_c + T_ϵ`.
    fn run_channel(how: Discretization) -> (f64, f64) {
        let h = 1e-3;
        let delta = |t: f64| 0.7 * t.sin() + 0.3;
        let mut ch = PtChannel::new(gains(0.1, 1.0, 0.7), how);
        let mut z = 0.5;
        let mut worst_after = 0.0f64;
        let mut worst_before = 0.0f64;
        for k in 0..5000 {
            let t = k as f64 * h;
            let a = (2.0 * t).cos();
            let z_dot = a + delta(t);
            let d_hat = ch.update(z, z_dot, a, h);
            let err = (d_hat - delta(t)).abs();
            // T_ϵ for ϵ = 0.0005 (|δ − δ̂| ≤ k03 ϵ + ϵ²/2 ≈ 0.01): ln(1 + 2·20/ϵ)/20
            if t > 0.1 + (1.0f64 + 40.0 / 0.0005).ln() / 20.0 {
                worst_after = worst_after.max(err);
            } else {
                worst_before = worst_before.max(err);
            }
            // exact integration of z over the step (a and δ smooth)
            let t1 = t + h;
            z += ((2.0 * t1).sin() - (2.0 * t).sin()) / 2.0 + 0.7 * (t.cos() - t1.cos()) + 0.3 * h;
        }
        (worst_before, worst_after)
    }

    #[test]
    fn channel_settles_within_its_bound_implicit() {
        let (before, after) = run_channel(Discretization::Implicit);
        assert!(before > 0.2, "the start error must be visible: {before}");
        // one-step lag of a measured rate: |δ̇| h ≤ 0.7e-3, plus the ϵ-ball
        assert!(after < 0.011, "implicit: {after}");
    }

    #[test]
    fn channel_settles_within_its_bound_explicit() {
        let (_, after) = run_channel(Discretization::Explicit);
        // explicit Euler chatters by h·(scale k02 + ε0 k03 + ε1) ≈ 0.031
        assert!(after < 0.05, "explicit: {after}");
    }

    #[test]
    fn channel_rejects_wrong_sign_drift() {
        // If the drift a is wrong by a constant c, δ̂ absorbs it: it estimates
        // everything the model does not explain. Here that is δ + c.
        let h = 1e-3;
        let mut ch = PtChannel::new(gains(0.1, 3.0, 1.0), Discretization::Implicit);
        let mut z: f64 = 0.0;
        let mut d_hat = 0.0;
        for _ in 0..3000 {
            let z_dot = 1.5; // true a = 1.0, δ = 0.5
            d_hat = ch.update(z, z_dot, 0.2, h); // claimed a = 0.2
            z += z_dot * h;
        }
        assert!((d_hat - 1.3).abs() < 1e-3, "{d_hat}");
    }
}
