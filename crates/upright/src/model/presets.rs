//! Built-in scenarios. Each is a scenario file in `crates/upright/presets/`, compiled in, so a
//! preset and a file are read by the same code and cannot drift apart.

/// A built-in scenario.
#[derive(Debug, Clone, Copy)]
pub struct ScenarioPreset {
    /// Name used with `preset = "..."` at the top of a scenario file.
    pub name: &'static str,
    /// The scenario file's text.
    pub toml: &'static str,
}

impl ScenarioPreset {
    /// Looks a preset up by name.
    pub fn find(name: &str) -> Option<&'static ScenarioPreset> {
        SCENARIO_PRESETS.iter().find(|p| p.name == name)
    }

    /// The `description` line of the preset's file.
    pub fn description(&self) -> &'static str {
        self.toml
            .lines()
            .find_map(|l| l.strip_prefix("description = \""))
            .and_then(|l| l.strip_suffix('"'))
            .unwrap_or("")
    }
}

macro_rules! preset {
    ($name:literal) => {
        ScenarioPreset {
            name: $name,
            toml: include_str!(concat!("../../presets/", $name, ".toml")),
        }
    };
}

/// The built-in scenarios.
pub const SCENARIO_PRESETS: &[ScenarioPreset] = &[
    preset!("default"),
    preset!("report-2021-low-front"),
    preset!("report-2021-low-back"),
    preset!("report-2021-high-front"),
    preset!("report-2021-high-back"),
    preset!("lean-release"),
];
