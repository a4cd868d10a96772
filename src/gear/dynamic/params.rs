//! Parameter files of the 12-DOF dynamic model (`gearfe-dte/1`, TOML).
//!
//! One file describes one gear set on its shafts, bearings, couplings, flywheels, motor and load,
//! with damping ratios, optional shaft collars and the source of the mesh excitation. Every key
//! carries its SI unit; unknown keys are refused. See `docs/DTE.md` section 2 for the layout and
//! `decks/dte/*.toml` for the thesis sets.

use crate::formats::FormatError;
use crate::limits;
use serde::Deserialize;
use std::path::{Path, PathBuf};

pub const FORMAT: &str = "gearfe-dte/1";

/// How the shaft bending spring enters the gear's lateral equation (thesis eqs. 7.5, 7.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ShaftTerm {
    /// `ksh (2 x5 - x1 - x2)`: one spring `ksh` from the gear to each of its two bearings. The
    /// only form derivable from a potential (a shaft translating rigidly on its bearings is not
    /// loaded). Used by every deck.
    #[default]
    TwoSided,
    /// `ksh (x5 - x1 - x2)` as printed in the thesis and as implemented in its SIMNON model
    /// (app. E: `a1 = (Km + Ksh)/mp`). Kept only to reproduce the thesis' own numbers; it loads a
    /// rigidly translating shaft and is indefinite when kb < ksh.
    Printed,
}

/// Damping ratios, turned into dashpots by documented closed forms (`docs/DTE.md` 2.3).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// Mesh: c_m = 2 zeta sqrt(k_m m_e), m_e = J1 J2 / (J1 r2^2 + J2 r1^2) (thesis: 0.10).
    pub mesh_ratio: f64,
    /// Bearing supports and shaft bending springs, stiffness proportional so that the in-phase
    /// lateral mode of each gear has this ratio (thesis: 0.02 for the bearings).
    pub support_ratio: f64,
    /// Couplings: each coupling's dashpot gives the drive-train mode it dominates this ratio
    /// (the thesis has none; rubber couplings are damped, and without it the flywheel modes
    /// never settle).
    #[serde(default = "default_coupling_ratio")]
    pub coupling_ratio: f64,
}

fn default_coupling_ratio() -> f64 {
    0.02
}

/// Extra mass and polar inertia carried by each gear's lateral and rotational DOF (shaft
/// collars of thesis section 7.3.2, or the `extra_inertia` effect).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Collars {
    #[serde(default)]
    pub pinion_mass_kg: f64,
    #[serde(default)]
    pub pinion_inertia_kg_m2: f64,
    #[serde(default)]
    pub gear_mass_kg: f64,
    #[serde(default)]
    pub gear_inertia_kg_m2: f64,
}

/// The rotation a speed controller holds (thesis fig. 5.2: the inverter drives the motor).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlledDof {
    /// The motor (theta4).
    Motor,
    /// The input flywheel (theta3).
    InputFlywheel,
    /// The pinion shaft (theta1): the input shaft speed itself is held.
    Pinion,
}

/// A speed controller: a torque `-c (theta' - Omega)` on one rotation, i.e. a dashpot to the
/// uniformly rotating reference (a proportional speed loop). Large `c` holds the speed
/// (prescribed-speed boundary); it acts only on vibration, never on the mean torques, so the
/// static solution and the free-free rigid-body mode at w = 0 are unchanged.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedController {
    pub held: ControlledDof,
    /// c [N m s/rad].
    pub damping_n_m_s_per_rad: f64,
}

/// Where the loaded static TE y_s and the mesh stiffness k_m come from.
#[derive(Clone, Debug, PartialEq)]
pub enum ExcitationSpec {
    /// Analytic stand-in: rectangular single/double-contact stiffness wave with the deck's mean
    /// stiffness, y_s = W / k(phi) + a sinusoidal profile error at mesh frequency.
    Rectangular {
        contact_ratio: f64,
        /// k_single / k_double.
        single_to_double_stiffness: f64,
        /// Peak amplitude of a geometric error at mesh frequency [m] (0 for perfect involutes).
        mesh_error_m: f64,
        samples_per_mesh: usize,
    },
    /// A static (slow-roll) `te-record/1` file with the deck's mean mesh stiffness.
    TeRecord { path: PathBuf },
    /// A rig file for the static TE solver (`gear::ste`), at each run's torque.
    Rig { path: PathBuf },
}

/// A validated parameter set. SI units throughout.
#[derive(Clone, Debug, PartialEq)]
pub struct DynParams {
    pub name: String,
    pub pinion_teeth: u32,
    pub gear_teeth: u32,
    /// Base radii r1, r2 [m].
    pub pinion_base_radius_m: f64,
    pub gear_base_radius_m: f64,
    /// m: each bearing with its part of the shaft [kg].
    pub bearing_mass_kg: f64,
    pub pinion_mass_kg: f64,
    pub gear_mass_kg: f64,
    pub pinion_inertia_kg_m2: f64,
    pub gear_inertia_kg_m2: f64,
    pub input_flywheel_inertia_kg_m2: f64,
    pub motor_inertia_kg_m2: f64,
    pub output_flywheel_inertia_kg_m2: f64,
    pub load_inertia_kg_m2: f64,
    /// Mean mesh stiffness k_m [N/m].
    pub mesh_stiffness_n_per_m: f64,
    /// k_b: each bearing to ground (bearing plus casing support) [N/m].
    pub bearing_support_n_per_m: f64,
    /// k_sh: shaft (and gear body) bending spring between a gear and each of its bearings [N/m].
    pub shaft_bending_n_per_m: f64,
    /// k13 (pinion - input flywheel), k34 (input flywheel - motor), k25 (gear - output
    /// flywheel), k56 (output flywheel - load) [N m/rad].
    pub input_coupling_n_m_per_rad: f64,
    pub motor_coupling_n_m_per_rad: f64,
    pub output_coupling_n_m_per_rad: f64,
    pub load_coupling_n_m_per_rad: f64,
    pub shaft_term: ShaftTerm,
    pub damping: Damping,
    pub collars: Collars,
    /// Optional speed controller (`[drive]`); None: the motor is a free inertia.
    pub speed_controller: Option<SpeedController>,
    /// Default operating pinion torque [N m].
    pub pinion_torque_nm: f64,
    pub excitation: ExcitationSpec,
    /// The file it came from (for relative paths and messages).
    pub source_path: Option<PathBuf>,
}

// ---- TOML schema -------------------------------------------------------------------------

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileToml {
    format: String,
    name: String,
    gears: GearsToml,
    mass: MassToml,
    stiffness: StiffToml,
    damping: Damping,
    #[serde(default)]
    collars: Collars,
    #[serde(default)]
    drive: DriveToml,
    operating: OperatingToml,
    excitation: ExcToml,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GearsToml {
    pinion_teeth: u32,
    gear_teeth: u32,
    pinion_base_radius_m: f64,
    gear_base_radius_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MassToml {
    bearing_mass_kg: f64,
    pinion_mass_kg: f64,
    gear_mass_kg: f64,
    pinion_inertia_kg_m2: f64,
    gear_inertia_kg_m2: f64,
    input_flywheel_inertia_kg_m2: f64,
    motor_inertia_kg_m2: f64,
    output_flywheel_inertia_kg_m2: f64,
    load_inertia_kg_m2: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StiffToml {
    mesh_stiffness_n_per_m: f64,
    bearing_support_n_per_m: f64,
    shaft_bending_n_per_m: f64,
    input_coupling_n_m_per_rad: f64,
    motor_coupling_n_m_per_rad: f64,
    output_coupling_n_m_per_rad: f64,
    load_coupling_n_m_per_rad: f64,
    #[serde(default)]
    shaft_term: ShaftTerm,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct DriveToml {
    speed_controller: Option<SpeedController>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OperatingToml {
    pinion_torque_nm: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExcToml {
    source: String,
    contact_ratio: Option<f64>,
    single_to_double_stiffness: Option<f64>,
    mesh_error_m: Option<f64>,
    samples_per_mesh: Option<usize>,
    path: Option<String>,
}

/// 1-based (line, column) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let off = offset.min(text.len());
    let before = &text[..off];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, col)
}

/// Location of `key = ...` inside `[section]` (or at top level for section ""), for value
/// errors found after parsing. Falls back to the section header, then to line 0.
fn locate(text: &str, section: &str, key: &str) -> (usize, usize) {
    let mut current = String::new();
    let mut section_line = 0;
    for (i, raw) in text.lines().enumerate() {
        let l = raw.trim_start();
        if let Some(rest) = l.strip_prefix('[') {
            current = rest.split(']').next().unwrap_or("").trim().to_string();
            if current == section {
                section_line = i + 1;
            }
            continue;
        }
        if current == section {
            if let Some(after) = l.strip_prefix(key) {
                if after.trim_start().starts_with('=') {
                    let col = raw.len() - l.len() + 1;
                    return (i + 1, col);
                }
            }
        }
    }
    (section_line, 1)
}

impl DynParams {
    /// Read and validate a parameter file.
    pub fn read(path: &Path) -> Result<DynParams, FormatError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FormatError::new(path, 0, format!("cannot read file: {e}")))?;
        Self::parse(path, &text)
    }

    /// Parse and validate parameter text (`path` names the file in messages and anchors
    /// relative excitation paths).
    pub fn parse(path: &Path, text: &str) -> Result<DynParams, FormatError> {
        let f: FileToml = toml::from_str(text).map_err(|e| {
            let (line, col) = e.span().map_or((0, 1), |s| line_col(text, s.start));
            FormatError::new(path, line, e.message().trim().to_string()).at(col)
        })?;
        let err = |section: &str, key: &str, msg: String| {
            let (line, col) = locate(text, section, key);
            let full = if section.is_empty() {
                key.to_string()
            } else {
                format!("{section}.{key}")
            };
            FormatError::new(path, line, format!("{full}: {msg}")).at(col)
        };
        if f.format != FORMAT {
            return Err(err(
                "",
                "format",
                format!("expected \"{FORMAT}\", found \"{}\"", f.format),
            ));
        }
        // Every real is checked against its physical range (limits) so that no absurd
        // value (a 1e-200 m radius) can turn into a non-finite number downstream.
        let ranged = |section: &str, key: &str, v: f64, r: limits::Range| {
            r.check(v).map_err(|m| err(section, key, m))
        };
        for (k, z) in [
            ("pinion_teeth", f.gears.pinion_teeth),
            ("gear_teeth", f.gears.gear_teeth),
        ] {
            if !(3..=limits::MAX_TEETH).contains(&z) {
                return Err(err(
                    "gears",
                    k,
                    format!("{z}: expected 3..={} teeth", limits::MAX_TEETH),
                ));
            }
        }
        let g = &f.gears;
        ranged(
            "gears",
            "pinion_base_radius_m",
            g.pinion_base_radius_m,
            limits::RADIUS_M,
        )?;
        ranged(
            "gears",
            "gear_base_radius_m",
            g.gear_base_radius_m,
            limits::RADIUS_M,
        )?;
        let m = &f.mass;
        for (k, v, r) in [
            ("bearing_mass_kg", m.bearing_mass_kg, limits::MASS_KG),
            ("pinion_mass_kg", m.pinion_mass_kg, limits::MASS_KG),
            ("gear_mass_kg", m.gear_mass_kg, limits::MASS_KG),
            (
                "pinion_inertia_kg_m2",
                m.pinion_inertia_kg_m2,
                limits::INERTIA_KG_M2,
            ),
            (
                "gear_inertia_kg_m2",
                m.gear_inertia_kg_m2,
                limits::INERTIA_KG_M2,
            ),
            (
                "input_flywheel_inertia_kg_m2",
                m.input_flywheel_inertia_kg_m2,
                limits::INERTIA_KG_M2,
            ),
            (
                "motor_inertia_kg_m2",
                m.motor_inertia_kg_m2,
                limits::INERTIA_KG_M2,
            ),
            (
                "output_flywheel_inertia_kg_m2",
                m.output_flywheel_inertia_kg_m2,
                limits::INERTIA_KG_M2,
            ),
            (
                "load_inertia_kg_m2",
                m.load_inertia_kg_m2,
                limits::INERTIA_KG_M2,
            ),
        ] {
            ranged("mass", k, v, r)?;
        }
        let s = &f.stiffness;
        let (lin, tor) = (limits::STIFFNESS_N_PER_M, limits::TORSIONAL_N_M_PER_RAD);
        for (k, v, r) in [
            ("mesh_stiffness_n_per_m", s.mesh_stiffness_n_per_m, lin),
            ("bearing_support_n_per_m", s.bearing_support_n_per_m, lin),
            ("shaft_bending_n_per_m", s.shaft_bending_n_per_m, lin),
            (
                "input_coupling_n_m_per_rad",
                s.input_coupling_n_m_per_rad,
                tor,
            ),
            (
                "motor_coupling_n_m_per_rad",
                s.motor_coupling_n_m_per_rad,
                tor,
            ),
            (
                "output_coupling_n_m_per_rad",
                s.output_coupling_n_m_per_rad,
                tor,
            ),
            (
                "load_coupling_n_m_per_rad",
                s.load_coupling_n_m_per_rad,
                tor,
            ),
        ] {
            ranged("stiffness", k, v, r)?;
        }
        let d = &f.damping;
        ranged("damping", "mesh_ratio", d.mesh_ratio, limits::DAMPING_RATIO)?;
        ranged(
            "damping",
            "support_ratio",
            d.support_ratio,
            limits::DAMPING_RATIO,
        )?;
        ranged(
            "damping",
            "coupling_ratio",
            d.coupling_ratio,
            limits::DAMPING_RATIO,
        )?;
        let c = &f.collars;
        ranged(
            "collars",
            "pinion_mass_kg",
            c.pinion_mass_kg,
            limits::EXTRA_MASS_KG,
        )?;
        ranged(
            "collars",
            "pinion_inertia_kg_m2",
            c.pinion_inertia_kg_m2,
            limits::EXTRA_INERTIA_KG_M2,
        )?;
        ranged(
            "collars",
            "gear_mass_kg",
            c.gear_mass_kg,
            limits::EXTRA_MASS_KG,
        )?;
        ranged(
            "collars",
            "gear_inertia_kg_m2",
            c.gear_inertia_kg_m2,
            limits::EXTRA_INERTIA_KG_M2,
        )?;
        if let Some(sc) = &f.drive.speed_controller {
            ranged(
                "drive.speed_controller",
                "damping_n_m_s_per_rad",
                sc.damping_n_m_s_per_rad,
                limits::DASHPOT_N_M_S_PER_RAD,
            )?;
        }
        let t = ranged(
            "operating",
            "pinion_torque_nm",
            f.operating.pinion_torque_nm,
            limits::TORQUE_NM,
        )?;
        let e = &f.excitation;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let need_path = |what: &str| -> Result<PathBuf, FormatError> {
            let p = e.path.as_ref().ok_or_else(|| {
                err(
                    "excitation",
                    "source",
                    format!("source = \"{what}\" needs `path = \"...\"`"),
                )
            })?;
            let p = PathBuf::from(p);
            Ok(if p.is_absolute() { p } else { base.join(p) })
        };
        let excitation = match e.source.as_str() {
            "rectangular" => {
                let cr = e.contact_ratio.unwrap_or(1.668);
                if !(cr.is_finite() && cr > 1.0 && cr < 2.0) {
                    return Err(err(
                        "excitation",
                        "contact_ratio",
                        format!("must lie in (1, 2) for the single/double wave, found {cr}"),
                    ));
                }
                let rho = e.single_to_double_stiffness.unwrap_or(0.6);
                if !(rho.is_finite() && rho > 0.0 && rho <= 1.0) {
                    return Err(err(
                        "excitation",
                        "single_to_double_stiffness",
                        format!("must lie in (0, 1], found {rho}"),
                    ));
                }
                let em = ranged(
                    "excitation",
                    "mesh_error_m",
                    e.mesh_error_m.unwrap_or(0.0),
                    limits::ERROR_M,
                )?;
                let spm = e.samples_per_mesh.unwrap_or(64);
                if !(8..=limits::MAX_SAMPLES_PER_MESH).contains(&spm) {
                    return Err(err(
                        "excitation",
                        "samples_per_mesh",
                        format!("expected 8..={}, found {spm}", limits::MAX_SAMPLES_PER_MESH),
                    ));
                }
                let n = limits::basic_period_samples(spm, g.pinion_teeth, g.gear_teeth);
                limits::check_dte_samples(n).map_err(|m| {
                    err(
                        "excitation",
                        "samples_per_mesh",
                        format!("{spm} with {}:{} teeth: {m}", g.pinion_teeth, g.gear_teeth),
                    )
                })?;
                ExcitationSpec::Rectangular {
                    contact_ratio: cr,
                    single_to_double_stiffness: rho,
                    mesh_error_m: em,
                    samples_per_mesh: spm,
                }
            }
            "te_record" => ExcitationSpec::TeRecord {
                path: need_path("te_record")?,
            },
            "rig" => ExcitationSpec::Rig {
                path: need_path("rig")?,
            },
            other => {
                return Err(err(
                    "excitation",
                    "source",
                    format!(
                        "expected \"rectangular\", \"te_record\" or \"rig\", found \"{other}\""
                    ),
                ))
            }
        };
        Ok(DynParams {
            name: f.name,
            pinion_teeth: g.pinion_teeth,
            gear_teeth: g.gear_teeth,
            pinion_base_radius_m: g.pinion_base_radius_m,
            gear_base_radius_m: g.gear_base_radius_m,
            bearing_mass_kg: m.bearing_mass_kg,
            pinion_mass_kg: m.pinion_mass_kg,
            gear_mass_kg: m.gear_mass_kg,
            pinion_inertia_kg_m2: m.pinion_inertia_kg_m2,
            gear_inertia_kg_m2: m.gear_inertia_kg_m2,
            input_flywheel_inertia_kg_m2: m.input_flywheel_inertia_kg_m2,
            motor_inertia_kg_m2: m.motor_inertia_kg_m2,
            output_flywheel_inertia_kg_m2: m.output_flywheel_inertia_kg_m2,
            load_inertia_kg_m2: m.load_inertia_kg_m2,
            mesh_stiffness_n_per_m: s.mesh_stiffness_n_per_m,
            bearing_support_n_per_m: s.bearing_support_n_per_m,
            shaft_bending_n_per_m: s.shaft_bending_n_per_m,
            input_coupling_n_m_per_rad: s.input_coupling_n_m_per_rad,
            motor_coupling_n_m_per_rad: s.motor_coupling_n_m_per_rad,
            output_coupling_n_m_per_rad: s.output_coupling_n_m_per_rad,
            load_coupling_n_m_per_rad: s.load_coupling_n_m_per_rad,
            shaft_term: s.shaft_term,
            damping: f.damping,
            collars: f.collars,
            speed_controller: f.drive.speed_controller,
            pinion_torque_nm: t,
            excitation,
            source_path: Some(path.to_path_buf()),
        })
    }

    /// Gear ratio z_gear / z_pinion.
    pub fn ratio(&self) -> f64 {
        self.gear_teeth as f64 / self.pinion_teeth as f64
    }

    /// Pinion revolutions in one basic mesh period: z_gear / gcd(z_pinion, z_gear).
    pub fn basic_period_pinion_revs(&self) -> u32 {
        let (mut a, mut b) = (self.pinion_teeth, self.gear_teeth);
        while b != 0 {
            (a, b) = (b, a % b);
        }
        self.gear_teeth / a.max(1)
    }

    /// Static mesh load W0 = T / r1 [N] at pinion torque `t` [N m].
    pub fn mesh_load_n(&self, pinion_torque_nm: f64) -> f64 {
        pinion_torque_nm / self.pinion_base_radius_m
    }

    /// Pinion and gear mass/inertia including collars.
    pub fn gear_body(&self) -> [f64; 4] {
        [
            self.pinion_mass_kg + self.collars.pinion_mass_kg,
            self.gear_mass_kg + self.collars.gear_mass_kg,
            self.pinion_inertia_kg_m2 + self.collars.pinion_inertia_kg_m2,
            self.gear_inertia_kg_m2 + self.collars.gear_inertia_kg_m2,
        ]
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) const SAMPLE: &str = r#"
format = "gearfe-dte/1"
name = "sample"

[gears]
pinion_teeth = 32
gear_teeth = 32
pinion_base_radius_m = 0.0463
gear_base_radius_m = 0.0463

[mass]
bearing_mass_kg = 0.127
pinion_mass_kg = 1.334
gear_mass_kg = 1.334
pinion_inertia_kg_m2 = 0.0025
gear_inertia_kg_m2 = 0.0025
input_flywheel_inertia_kg_m2 = 0.3726
motor_inertia_kg_m2 = 0.0746
output_flywheel_inertia_kg_m2 = 0.6023
load_inertia_kg_m2 = 0.0113

[stiffness]
mesh_stiffness_n_per_m = 3.0e8
bearing_support_n_per_m = 2.2e7
shaft_bending_n_per_m = 4.6e6
input_coupling_n_m_per_rad = 950.0
motor_coupling_n_m_per_rad = 2820.0
output_coupling_n_m_per_rad = 740.0
load_coupling_n_m_per_rad = 1506.0

[damping]
mesh_ratio = 0.10
support_ratio = 0.02

[operating]
pinion_torque_nm = 40.0

[excitation]
source = "rectangular"
"#;

    #[test]
    fn parses_sample_and_derives_loads() {
        let p = DynParams::parse(Path::new("s.toml"), SAMPLE).unwrap();
        assert_eq!(p.basic_period_pinion_revs(), 1);
        assert!((p.mesh_load_n(40.0) - 40.0 / 0.0463).abs() < 1e-9);
        assert_eq!(p.damping.coupling_ratio, 0.02);
        assert!(matches!(
            p.excitation,
            ExcitationSpec::Rectangular {
                samples_per_mesh: 64,
                ..
            }
        ));
    }

    #[test]
    fn errors_name_file_line_column_and_field() {
        let bad = SAMPLE.replace("gear_mass_kg = 1.334", "gear_mass_kg = -1.0");
        let e = DynParams::parse(Path::new("s.toml"), &bad).unwrap_err();
        let s = e.to_string();
        assert!(
            s.starts_with("s.toml:14:1: mass.gear_mass_kg: -1 kg is outside the accepted range"),
            "{s}"
        );
        let unknown = SAMPLE.replace("[damping]\n", "[damping]\nmesh_ratoi = 0.1\n");
        let e = DynParams::parse(Path::new("s.toml"), &unknown).unwrap_err();
        assert!(e.to_string().contains("mesh_ratoi"), "{e}");
        assert!(e.line > 0 && e.column.is_some(), "{e:?}");
        let bad = SAMPLE.replace(
            "[operating]",
            "[drive.speed_controller]\nheld = \"motor\"\ndamping_n_m_s_per_rad = -1.0\n\n[operating]",
        );
        let e = DynParams::parse(Path::new("s.toml"), &bad).unwrap_err();
        assert!(
            e.to_string()
                .contains("drive.speed_controller.damping_n_m_s_per_rad"),
            "{e}"
        );
        let src = SAMPLE.replace("source = \"rectangular\"", "source = \"magic\"");
        let e = DynParams::parse(Path::new("s.toml"), &src).unwrap_err();
        assert!(e.to_string().contains("excitation.source"), "{e}");
    }
}
