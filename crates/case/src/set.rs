//! `--set key=value` overrides of a case.

use crate::error::CaseError;
use crate::schema::{Case, Kernel};
use std::path::PathBuf;

/// The keys [`Case::set`] accepts (`constants.NAME` for any constant name).
pub const SET_KEYS: [&str; 32] = [
    "resolution",
    "resolution.divisions",
    "resolution.length",
    "end_time",
    "physics.nu",
    "physics.rho0",
    "numerics.h_over_dx",
    "numerics.delta",
    "numerics.cfl",
    "numerics.c0",
    "numerics.u_max",
    "numerics.kernel",
    "numerics.background_pressure",
    "numerics.shifting",
    "numerics.wall_contact",
    "numerics.ghost_divergence",
    "numerics.max_density_deviation",
    "numerics.density_gradient",
    "numerics.mirror_fit_min_det",
    "numerics.mirror_fit_bounded",
    "numerics.shifting_carries_fields",
    "numerics.viscous_term",
    "output.energy",
    "output.dir",
    "output.series",
    "output.frames",
    "output.probes",
    "output.checkpoint",
    "output.frame_format",
    "constants.NAME",
    "solids.NAME.shape",
    "open_boundaries.NAME.pressure",
];

impl Case {
    /// Overrides one value (`--set key=value`) and re-checks the whole case. Numbers are
    /// plain (`0.01`, `1e-4`); optional values accept `None`, a number or `Some(number)`;
    /// `numerics.kernel` takes `Gaussian` or `WendlandC2`. On error the case may hold the
    /// new value: the caller should stop.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), CaseError> {
        self.apply(key, value)?;
        self.check()
    }

    /// Applies several overrides in order, then checks once (so that intermediate states
    /// need not be consistent).
    pub fn set_all<'a>(
        &mut self,
        pairs: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<(), CaseError> {
        for (k, v) in pairs {
            self.apply(k, v)?;
        }
        self.check()
    }

    /// Applies one override without checking.
    fn apply(&mut self, key: &str, value: &str) -> Result<(), CaseError> {
        let raw = value;
        let value = value.trim();
        let bad = |what: &str| CaseError::Set {
            origin: self.origin.clone(),
            key: key.to_string(),
            value: raw.to_string(),
            problem: format!("the value is not {what}"),
            fix: format!("write e.g. `--set {key}={}`", example(key)),
        };
        let num = || value.parse::<f64>().map_err(|_| bad("a number"));
        let opt = || -> Result<Option<f64>, CaseError> {
            if value == "None" {
                return Ok(None);
            }
            let inner = value
                .strip_prefix("Some(")
                .and_then(|s| s.strip_suffix(')'))
                .unwrap_or(value);
            inner
                .trim()
                .parse::<f64>()
                .map(Some)
                .map_err(|_| bad("a number or None"))
        };
        let boolean = || match value {
            "true" => Ok(true),
            "false" => Ok(false),
            _ => Err(bad("true or false")),
        };
        match key {
            "resolution" | "resolution.divisions" => {
                self.resolution.divisions = value
                    .parse::<u32>()
                    .map_err(|_| bad("a whole number of divisions"))?;
            }
            "resolution.length" => self.resolution.length = num()?,
            "end_time" => self.end_time = num()?,
            "physics.nu" => self.physics.nu = num()?,
            "physics.rho0" => self.physics.rho0 = num()?,
            "numerics.h_over_dx" => self.numerics.h_over_dx = num()?,
            "numerics.delta" => self.numerics.delta = num()?,
            "numerics.cfl" => self.numerics.cfl = num()?,
            "numerics.c0" => self.numerics.c0 = opt()?,
            "numerics.u_max" => self.numerics.u_max = opt()?,
            "numerics.kernel" => {
                self.numerics.kernel = match value {
                    "Gaussian" => Kernel::Gaussian,
                    "WendlandC2" => Kernel::WendlandC2,
                    _ => return Err(bad("a kernel (Gaussian or WendlandC2)")),
                }
            }
            "numerics.background_pressure" => self.numerics.background_pressure = num()?,
            "numerics.max_density_deviation" => self.numerics.max_density_deviation = num()?,
            "numerics.mirror_fit_min_det" => self.numerics.mirror_fit_min_det = num()?,
            "numerics.shifting" => {
                self.numerics.shifting = match value {
                    "None" => None,
                    "Sun2017" | "Some(Sun2017)" => Some(crate::ShiftingChoice::Sun2017),
                    "Fickian" | "Some(Fickian)" => Some(crate::ShiftingChoice::Fickian),
                    _ => return Err(bad("None, Sun2017 or Fickian")),
                }
            }
            "numerics.wall_contact" => self.numerics.wall_contact = boolean()?,
            "numerics.mirror_fit_bounded" => self.numerics.mirror_fit_bounded = boolean()?,
            "numerics.viscous_term" => {
                self.numerics.viscous_term = match value {
                    "MonaghanGingold" => crate::schema::ViscousTermChoice::MonaghanGingold,
                    "CentralSmooth" => crate::schema::ViscousTermChoice::CentralSmooth,
                    _ => return Err(bad("MonaghanGingold or CentralSmooth")),
                }
            }
            "numerics.shifting_carries_fields" => {
                self.numerics.shifting_carries_fields = boolean()?
            }
            "numerics.density_gradient" => {
                self.numerics.density_gradient = match value {
                    "EveryStage" => crate::schema::DensityGradientChoice::EveryStage,
                    "StepStart" => crate::schema::DensityGradientChoice::StepStart,
                    _ => return Err(bad("EveryStage or StepStart")),
                }
            }
            "numerics.ghost_divergence" => {
                self.numerics.ghost_divergence = match value {
                    "Auto" => crate::schema::GhostDivergence::Auto,
                    "Mirror" => crate::schema::GhostDivergence::Mirror,
                    "Wall" => crate::schema::GhostDivergence::Wall,
                    _ => return Err(bad("Auto, Mirror or Wall")),
                }
            }
            "output.dir" => {
                let v = value.trim_matches('"');
                if v.is_empty() {
                    return Err(bad("a folder path"));
                }
                self.output.dir = PathBuf::from(v);
            }
            "output.energy" => {
                self.output.energy = match value {
                    "None" | "false" | "off" => None,
                    "true" | "on" | "Some" => Some(crate::EnergySpec::default()),
                    "budget" => Some(crate::EnergySpec {
                        mls: false,
                        ..Default::default()
                    }),
                    _ => Some(crate::EnergySpec {
                        interval: opt()?,
                        ..Default::default()
                    }),
                }
            }
            "output.series" => self.output.series = opt()?,
            "output.frames" => self.output.frames = opt()?,
            "output.probes" => self.output.probes = opt()?,
            "output.checkpoint" => self.output.checkpoint = opt()?,
            "output.frame_format" => {
                self.output.frame_format = match value {
                    "Ascii" => crate::FrameFormat::Ascii,
                    "Binary" => crate::FrameFormat::Binary,
                    "Compact" => crate::FrameFormat::Compact,
                    _ => return Err(bad("a frame format (Ascii, Binary or Compact)")),
                }
            }
            _ => {
                if let Some(name) = key
                    .strip_prefix("solids.")
                    .and_then(|r| r.strip_suffix(".shape"))
                {
                    let shape: crate::schema::Shape = self.ron_value(key, raw, "a shape")?;
                    let names: Vec<String> = self.solids.iter().map(|s| s.name.clone()).collect();
                    let slot = self.solids.iter_mut().find(|s| s.name == name);
                    let Some(solid) = slot else {
                        return Err(self.no_such(key, raw, "solid", name, &names));
                    };
                    solid.shape = shape;
                    return Ok(());
                }
                if let Some(name) = key
                    .strip_prefix("open_boundaries.")
                    .and_then(|r| r.strip_suffix(".pressure"))
                {
                    let pressure: crate::schema::OpenPressure =
                        self.ron_value(key, raw, "a section pressure")?;
                    let names: Vec<String> = self
                        .open_boundaries
                        .iter()
                        .map(|s| s.name.clone())
                        .collect();
                    let slot = self.open_boundaries.iter_mut().find(|s| s.name == name);
                    let Some(section) = slot else {
                        return Err(self.no_such(key, raw, "open boundary", name, &names));
                    };
                    section.pressure = pressure;
                    return Ok(());
                }
                if let Some(name) = key.strip_prefix("constants.")
                    && !name.is_empty()
                {
                    let v = num()?;
                    // Only a constant of the case: a new one would be read by no formula.
                    let Some(slot) = self.constants.get_mut(name) else {
                        let known: Vec<&str> = self.constants.keys().map(|k| k.as_str()).collect();
                        let near = known.iter().find(|k| k.eq_ignore_ascii_case(name));
                        return Err(CaseError::Set {
                            origin: self.origin.clone(),
                            key: key.to_string(),
                            value: raw.to_string(),
                            problem: format!(
                                "the case has no constant `{name}` (its constants: {})",
                                if known.is_empty() {
                                    "none".to_string()
                                } else {
                                    known.join(", ")
                                }
                            ),
                            fix: match near {
                                Some(k) => format!("names are case-sensitive: `--set constants.{k}={raw}`"),
                                None => "set one of those, or add the constant to `constants` in the case file"
                                    .to_string(),
                            },
                        });
                    };
                    *slot = v;
                    return Ok(());
                }
                return Err(CaseError::Set {
                    origin: self.origin.clone(),
                    key: key.to_string(),
                    value: raw.to_string(),
                    problem: "unknown key".to_string(),
                    fix: format!("use one of {}", SET_KEYS.join(", ")),
                });
            }
        }
        Ok(())
    }
}

impl Case {
    /// Parses `raw` as a RON value of `T` (the case file's syntax) for the key `key`.
    fn ron_value<T: serde::de::DeserializeOwned>(
        &self,
        key: &str,
        raw: &str,
        what: &str,
    ) -> Result<T, CaseError> {
        ron::Options::default()
            .from_str::<T>(raw.trim())
            .map_err(|e| CaseError::Set {
                origin: self.origin.clone(),
                key: key.to_string(),
                value: raw.to_string(),
                problem: format!("the value is not {what} in the case file's RON syntax ({e})"),
                fix: format!("write e.g. `--set '{key}={}'`", example(key)),
            })
    }

    /// The error of a key naming a solid or section the case does not have.
    fn no_such(&self, key: &str, raw: &str, kind: &str, name: &str, names: &[String]) -> CaseError {
        CaseError::Set {
            origin: self.origin.clone(),
            key: key.to_string(),
            value: raw.to_string(),
            problem: format!(
                "the case has no {kind} named `{name}` (its {kind}s: {})",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            ),
            fix: "name one of those (names are case-sensitive)".to_string(),
        }
    }
}

fn example(key: &str) -> &'static str {
    if key.starts_with("solids.") {
        return "Ball(centre: (0.5, 0.2), radius: 0.05)";
    }
    if key.starts_with("open_boundaries.") {
        return "Absorbing(level: 0.5, depth: 0.5, speed: 1.0)";
    }
    match key {
        "resolution" | "resolution.divisions" => "100",
        "numerics.c0" | "numerics.u_max" | "output.series" | "output.frames" | "output.probes"
        | "output.checkpoint" => "None",
        "numerics.kernel" => "WendlandC2",
        "output.frame_format" => "Binary",
        "numerics.wall_contact" | "numerics.mirror_fit_bounded" => "true",
        "numerics.shifting_carries_fields" => "true",
        "numerics.viscous_term" => "CentralSmooth",
        "numerics.ghost_divergence" => "Wall",
        "numerics.shifting" => "Fickian",
        "numerics.density_gradient" => "StepStart",
        "numerics.mirror_fit_min_det" => "3e-3",
        "output.energy" => "0.01 (interval in s), on, budget (without the MLS split), or None",
        "output.dir" => "out/run1",
        _ => "0.5",
    }
}
