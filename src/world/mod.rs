//! World files: JSON scenarios parsed raw ([`raw`]), validated once
//! ([`validate`]) into resolved types ([`resolved`]) that the rest of the code
//! runs on. Built-in worlds ship inside the binary ([`builtin`]).

pub mod builtin;
mod error;
pub mod raw;
pub mod resolved;
mod validate;
mod validate_disturbance;
mod validate_rapier;

pub use error::WorldError;
pub use resolved::*;
pub use validate::validate;

/// Parses and validates a world from JSON text; `origin` names the source in
/// error messages (a file path or a built-in name).
pub fn parse_world(text: &str, origin: &str) -> Result<World, WorldError> {
    let raw = raw::parse(text, origin)?;
    let unnamed = raw.name.is_none();
    let mut world = validate(raw).map_err(|e| e.with_origin(origin))?;
    if unnamed {
        let stem = std::path::Path::new(origin)
            .file_stem()
            .and_then(|s| s.to_str());
        world.name = stem.unwrap_or("world").to_string();
    }
    Ok(world)
}

/// Reads, parses and validates a world file.
pub fn load_world(path: &std::path::Path) -> Result<World, WorldError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| WorldError::Io {
        origin: origin.clone(),
        message: e.to_string(),
    })?;
    parse_world(&text, &origin)
}

/// The JSON Schema of the world format, pretty-printed.
pub fn schema_json() -> String {
    let schema = schemars::schema_for!(raw::RawWorld);
    serde_json::to_string_pretty(&schema).expect("a schema always serialises")
}
