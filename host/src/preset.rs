//! The report's figures by name (`fig1` .. `fig10`), as host scenes.

use spherecast_core::{FIGURES, figure};

use crate::{Error, HostScene};

/// The names of the presets, in order.
pub fn names() -> impl Iterator<Item = String> {
    FIGURES.map(|n| format!("fig{n}"))
}

/// The scene of preset `name` (`fig1` .. `fig10`).
///
/// # Errors
/// [`Error::UnknownPreset`] for any other name.
pub fn preset(name: &str) -> Result<HostScene, Error> {
    name.strip_prefix("fig")
        // Only the canonical spelling: `fig01` or `fig+1` is not a preset.
        .filter(|digits| !digits.starts_with(['0', '+']))
        .and_then(|digits| digits.parse::<u32>().ok())
        .and_then(figure::<16>)
        .map(|scene| scene.map_spheres(<[_]>::to_vec))
        .ok_or_else(|| Error::UnknownPreset(name.to_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_is_a_preset_and_nothing_else_is() {
        for name in names() {
            assert!(preset(&name).is_ok(), "{name}");
        }
        for name in ["fig0", "fig11", "fig01", "fig+1", "Fig1", "fig", "1", ""] {
            assert!(
                matches!(preset(name), Err(Error::UnknownPreset(_))),
                "{name:?} accepted"
            );
        }
    }
}
