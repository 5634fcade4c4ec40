//! The point-tracking law (project extension, MATH.md §8). P's world velocity
//! is `Rot(θ) [v − η_v, d (w − η_w) + μ]`, invertible in `(v, w)` for `d > 0`.
//! With `e_x = x_d − x`, `e_y = y_d − y` and `g = ṗ_d + (Φ_Tc(e_x), Φ_Tc(e_y))`:
//!
//! ```text
//! v = [Rot(−θ) g]_x + η̂_v
//! w = ([Rot(−θ) g]_y − μ̂) / d + η̂_w
//! ```
//!
//! Each axis obeys `ė = −Φ_Tc(e)` once the estimates are exact, so the
//! position error settles before `T_c` after the observers; the heading keeps
//! the crab angle `θ_e = asin((μ + d w_d) / v_d)`. Serves straight lines too.

use super::{ControlInput, ControlOutput, Controller};
use crate::math::{Discretization, PredefinedTime, to_body};
use crate::plant::Command;

/// The point-tracking law.
#[derive(Clone, Debug)]
pub struct PointTracking {
    /// `Φ_Tc` applied to each world axis.
    pub phi: PredefinedTime,
    /// How `Φ` is evaluated over a control period.
    pub discretization: Discretization,
}

impl Controller for PointTracking {
    fn name(&self) -> &'static str {
        "point"
    }

    fn term_names(&self) -> [&'static str; 4] {
        ["phi_x", "phi_y", "g_body_x", "g_body_y"]
    }

    fn control(&mut self, input: &ControlInput) -> ControlOutput {
        let (r, est, h) = (input.reference, input.estimate, input.h);
        let [x, y, theta] = input.pose;
        let (ex, ey) = (r.x - x, r.y - y);
        let phi_x = self.phi.phi_discrete(ex, h, self.discretization);
        let phi_y = self.phi.phi_discrete(ey, h, self.discretization);
        let (vx_d, vy_d) = r.velocity();
        let (gx, gy) = to_body(theta, vx_d + phi_x, vy_d + phi_y);
        let v = gx + est.eta_v;
        let w = (gy - est.mu) / input.d + est.eta_w;
        ControlOutput {
            command: Command { v, w },
            terms: [phi_x, phi_y, gx, gy],
        }
    }
}
