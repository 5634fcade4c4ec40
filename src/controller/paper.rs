//! The paper's predefined-time controller, Theorems 1–3 (eqs. 23, 30, 33) in
//! the convention of MATH.md §7, with the Section 3.3 redesign as an option
//! (MATH.md §8, Erratum E7):
//!
//! ```text
//! w    = w_d + η̂_w + Φ_Tc03(θ_e)                                   (23)
//! x_e* = (Φ_Tc04(y_e) − μ̂) / w_d − d                               (30)
//! s    = x_e − x_e*
//! ŷ̇_e = v_d sin θ_e − (x_e + d)(w − η̂_w) − μ̂
//! ẋ_e* = (Φ'_Tc04(y_e) ŷ̇_e − μ̂̇) / w_d − (Φ_Tc04(y_e) − μ̂) ẇ_d / w_d²
//! v    = v_d cos θ_e + y_e (w − η̂_w) + η̂_v − ẋ_e* + Φ_Tc05(s)       (33)
//! ```

use super::{ControlInput, ControlOutput, Controller, ControllerError};
use crate::math::{Discretization, PredefinedTime};
use crate::plant::Command;
use crate::reference::Reference;

/// The paper's controller.
#[derive(Clone, Debug)]
pub struct PaperController {
    /// `Φ_Tc03` on `θ_e` (Theorem 1).
    pub phi03: PredefinedTime,
    /// `Φ_Tc04` on `y_e` (Theorem 2).
    pub phi04: PredefinedTime,
    /// `Φ_Tc05` on `s` (Theorem 3).
    pub phi05: PredefinedTime,
    /// Smallest `|w_d|` accepted, rad/s (Erratum E5).
    pub w_min: f64,
    /// Keep the `μ̂̇` term of `ẋ_e*` (the print keeps it; default true).
    pub use_mu_hat_dot: bool,
    /// Track the Section 3.3 shifted point `x̂_d = x_d − (μ̂/w_d + d) cos θ`,
    /// `ŷ_d = y_d − (μ̂/w_d + d) sin θ` instead of the reference (default false).
    pub redesign: bool,
    /// How `Φ` is evaluated over a control period.
    pub discretization: Discretization,
}

impl PaperController {
    /// `Φ_Tc04(y_e)` as applied over the period, and its slope `Φ'` of MATH.md §7
    /// (the power term's: the sign term's derivative is zero almost everywhere;
    /// the implicit map's own slope is `1/h` in its dead band, which would
    /// amplify any model mismatch in `ŷ̇_e` by `1/h`).
    #[inline]
    fn phi_and_slope(&self, phi: &PredefinedTime, z: f64, h: f64) -> (f64, f64) {
        (phi.phi_discrete(z, h, self.discretization), phi.slope(z))
    }
}

impl Controller for PaperController {
    fn name(&self) -> &'static str {
        if self.redesign {
            "paper_redesign"
        } else {
            "paper"
        }
    }

    fn term_names(&self) -> [&'static str; 4] {
        ["phi03", "x_e_star", "s", "phi05"]
    }

    fn check_reference(
        &self,
        reference: &Reference,
        horizon: f64,
        dt: f64,
    ) -> Result<(), ControllerError> {
        let (w, t) = reference.min_abs_w(horizon, dt);
        if w < self.w_min {
            return Err(ControllerError::YawRateTooSmall {
                w,
                t,
                w_min: self.w_min,
            });
        }
        Ok(())
    }

    fn control(&mut self, input: &ControlInput) -> ControlOutput {
        let (r, est, h, d) = (input.reference, input.estimate, input.h, input.d);
        let mut e = input.errors;
        if self.redesign {
            // The shifted point lies (μ̂/w_d + d) behind the reference along the
            // robot's heading, so in the body frame only x_e moves.
            e.x -= est.mu / r.w + d;
        }
        let w_d = r.w;
        let phi03 = self.phi03.phi_discrete(e.theta, h, self.discretization);
        let w = w_d + est.eta_w + phi03;
        let (phi04, slope04) = self.phi_and_slope(&self.phi04, e.y, h);
        let x_e_star = (phi04 - est.mu) / w_d - d;
        let s = e.x - x_e_star;
        let y_e_dot_hat = r.v * e.theta.sin() - (e.x + d) * (w - est.eta_w) - est.mu;
        let mu_dot = if self.use_mu_hat_dot { est.mu_dot } else { 0.0 };
        let x_e_star_dot =
            (slope04 * y_e_dot_hat - mu_dot) / w_d - (phi04 - est.mu) * r.w_dot / (w_d * w_d);
        let phi05 = self.phi05.phi_discrete(s, h, self.discretization);
        let v = r.v * e.theta.cos() + e.y * (w - est.eta_w) + est.eta_v - x_e_star_dot + phi05;
        ControlOutput {
            command: Command { v, w },
            terms: [phi03, x_e_star, s, phi05],
        }
    }
}
