//! The twin of a world: the same scenario on the other plant.

use crate::plant::rapier::{GroundConfig, RapierConfig};
use crate::signal::Signal;
use crate::world::{PlantSpec, World};

/// Which plant the world file itself asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// A physics world: its twin is the kinematic model with zero slip.
    Physics,
    /// A kinematic world: its twin is the default rapier robot on ground of friction 1.
    Kinematic,
}

/// Base friction of the ground of a kinematic world's rapier twin.
pub const TWIN_FRICTION: f64 = 1.0;

/// The physics and kinematic worlds of a comparison, `(physics, kinematic, source)`.
///
/// The twin keeps everything but the plant: reference, robot (`d`, start pose,
/// start velocity), observer, controller, `dt`, `control_every`, duration,
/// seed and metrics. Its plant is
/// - for a physics world, [`PlantSpec::Kinematic`] with `η_v = η_w = μ = 0`:
///   the model the controller was designed on, without the slip it is meant
///   to reject; of the world's injected disturbances it keeps those that act
///   on both plants (command and sensor faults) and drops those that need
///   rapier (traction, forces, wheel and motor faults);
/// - for a kinematic world, [`PlantSpec::Rapier`] with
///   [`RapierConfig::default`] on uniform ground of friction [`TWIN_FRICTION`]:
///   the world's `η_v, η_w, μ` signals are dropped, slip is whatever the
///   bodies do; injected disturbances (all of which act on both plants) are
///   kept.
///
/// Both worlds record every plant step (`record_every = 1`), whatever the file
/// says: the replay of [`super::replay`] needs the command of every step.
pub fn pair(world: &World) -> (World, World, Source) {
    let mut original = world.clone();
    original.record_every = 1;
    let mut twin = original.clone();
    match world.plant {
        PlantSpec::Rapier(_) => {
            twin.name = format!("{}-kinematic-twin", world.name);
            twin.description = format!(
                "Kinematic twin of {}: the kinematic model (eq. 6) with zero slip and skid.",
                world.name
            );
            twin.plant = PlantSpec::Kinematic {
                eta_v: Signal::constant(0.0),
                eta_w: Signal::constant(0.0),
                mu: Signal::constant(0.0),
            };
            twin.disturbances.retain(|d| !d.needs_rapier());
            (original, twin, Source::Physics)
        }
        PlantSpec::Kinematic { .. } => {
            twin.name = format!("{}-rapier-twin", world.name);
            twin.description = format!(
                "Rapier twin of {}: the default rapier robot on uniform ground of friction {TWIN_FRICTION}.",
                world.name
            );
            twin.plant = PlantSpec::Rapier(RapierConfig {
                ground: GroundConfig::uniform(TWIN_FRICTION),
                ..RapierConfig::default()
            });
            (twin, original, Source::Kinematic)
        }
    }
}
