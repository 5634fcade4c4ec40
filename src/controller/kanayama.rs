//! Kanayama et al. (1990), "A stable tracking control method for an
//! autonomous mobile robot" (MATH.md §9):
//! `v = v_d cos θ_e + k_x x_e`, `w = w_d + v_d (k_y y_e + k_θ sin θ_e)`.
//! It ignores the disturbance estimates: it is the baseline without
//! disturbance rejection.

use super::{ControlInput, ControlOutput, Controller};
use crate::plant::Command;

/// Kanayama's tracking law.
#[derive(Clone, Debug)]
pub struct Kanayama {
    /// `k_x`, 1/s.
    pub k_x: f64,
    /// `k_y`, 1/m².
    pub k_y: f64,
    /// `k_θ`, 1/m.
    pub k_theta: f64,
}

impl Controller for Kanayama {
    fn name(&self) -> &'static str {
        "kanayama"
    }

    fn term_names(&self) -> [&'static str; 4] {
        ["kx_xe", "vd_ky_ye", "vd_kth_sin", "unused"]
    }

    fn control(&mut self, input: &ControlInput) -> ControlOutput {
        let (r, e) = (input.reference, input.errors);
        let a = self.k_x * e.x;
        let b = r.v * self.k_y * e.y;
        let c = r.v * self.k_theta * e.theta.sin();
        ControlOutput {
            command: Command {
                v: r.v * e.theta.cos() + a,
                w: r.w + b + c,
            },
            terms: [a, b, c, 0.0],
        }
    }
}
