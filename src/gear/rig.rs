//! Rig / gear-pair description files (`gearfe-rig/1`, TOML; every key in `docs/RIG.md`).
//!
//! A rig file holds the materials, the two gears, the operating point, the measured flank
//! errors (mean and per tooth), alignment, the compliance source, solver controls and an
//! `[[effects]]` list. [`Rig::from_toml_str`] validates it and turns the error tables and the
//! alignment into [`Effect`] terms ([`Rig::known_errors`]), so the static solver has one code
//! path for "known" errors, rig-file effects and `--with` effects.
//!
//! Errors carry `file:line:column` and the dotted key (`pinion.errors.profile_slope_m`).

use super::effects::{Effect, ReliefShape, WheelSel};
use super::geometry::{GearData, GeometryError, PairGeometry, Wheel};
use crate::formats::FormatError;
use crate::limits;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub const FORMAT: &str = "gearfe-rig/1";

/// Elastic material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    /// Density [kg/m^3] (optional; used by dynamic models).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_kg_per_m3: Option<f64>,
}

impl Material {
    pub fn steel() -> Self {
        Material {
            youngs_modulus_pa: 210e9,
            poisson_ratio: 0.3,
            density_kg_per_m3: Some(7850.0),
        }
    }
    pub fn nylon() -> Self {
        Material {
            youngs_modulus_pa: 3.19e9,
            poisson_ratio: 0.35,
            density_kg_per_m3: Some(1140.0),
        }
    }
}

/// Measured flank and pitch errors of one wheel. Mean values apply to every tooth; `*_per_tooth`
/// lists (one value per tooth, mesh numbering) add to the mean. Signs: + = material removed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct FlankErrors {
    /// Profile slope deviation over the active profile [m] (+ at the tip).
    pub profile_slope_m: f64,
    /// Profile fullness (parabolic bulge of extra material at mid-profile) [m].
    pub profile_fullness_m: f64,
    /// Tip relief at the tip [m].
    pub tip_relief_m: f64,
    /// Start of tip relief as a fraction of the active profile (0 SAP, 1 tip); default 0.6.
    pub tip_relief_start_roll_fraction: Option<f64>,
    /// `linear` (default) or `parabolic`.
    pub tip_relief_shape: ReliefShape,
    /// Lead slope deviation over the face width [m].
    pub lead_slope_m: f64,
    /// Lead crowning at each face end [m].
    pub lead_crowning_m: f64,
    /// Once-per-rev accumulated pitch error (runout) amplitude [m].
    pub runout_m: f64,
    /// Its phase [rad] (gap = runout_m cos(theta_wheel + phase)).
    pub runout_phase_rad: f64,
    /// Single pitch deviations per tooth [m] (mean removed, accumulated by the solver).
    pub single_pitch_m: Option<Vec<f64>>,
    /// Accumulated pitch deviations per tooth [m].
    pub accumulated_pitch_m: Option<Vec<f64>>,
    /// Per-tooth profile slope deviation from the mean [m].
    pub profile_slope_per_tooth_m: Option<Vec<f64>>,
    /// Per-tooth fullness deviation from the mean [m].
    pub profile_fullness_per_tooth_m: Option<Vec<f64>>,
    /// Per-tooth lead slope deviation from the mean [m].
    pub lead_slope_per_tooth_m: Option<Vec<f64>>,
}

/// One gear as written in a rig file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearSpec {
    pub teeth: u32,
    pub module_m: f64,
    #[serde(default = "d20")]
    pub pressure_angle_deg: f64,
    pub face_width_m: f64,
    #[serde(default = "d1")]
    pub addendum_coeff: f64,
    #[serde(default = "d125")]
    pub dedendum_coeff: f64,
    #[serde(default)]
    pub profile_shift_coeff: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root_radius_m: Option<f64>,
    #[serde(default)]
    pub helix_angle_deg: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bore_radius_m: Option<f64>,
    /// Name of an entry of `[materials]`.
    pub material: String,
    #[serde(default)]
    pub errors: FlankErrors,
}

fn d20() -> f64 {
    20.0
}
fn d1() -> f64 {
    1.0
}
fn d125() -> f64 {
    1.25
}

impl GearSpec {
    pub fn data(&self) -> GearData {
        GearData {
            teeth: self.teeth,
            module_m: self.module_m,
            pressure_angle_deg: self.pressure_angle_deg,
            face_width_m: self.face_width_m,
            addendum_coeff: self.addendum_coeff,
            dedendum_coeff: self.dedendum_coeff,
            profile_shift_coeff: self.profile_shift_coeff,
            tip_radius_m: self.tip_radius_m,
            root_radius_m: self.root_radius_m,
            helix_angle_deg: self.helix_angle_deg,
            bore_radius_m: self.bore_radius_m,
        }
    }
}

/// Operating point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Operating {
    /// Pinion (input) torque [N m].
    pub torque_nm: f64,
    /// Pinion speed [Hz]; 0 = static / slow roll.
    #[serde(default)]
    pub speed_hz: f64,
    /// Operating centre distance [m] (default: zero-backlash from the profile shifts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_distance_m: Option<f64>,
}

/// Shaft alignment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Alignment {
    /// Angular misalignment in the plane of action [m/m].
    pub misalignment_m_per_m: f64,
    /// Angular misalignment in the plane of the axes (centre distance varies over the face)
    /// [m/m].
    pub centre_misalignment_m_per_m: f64,
}

/// Which tooth-compliance model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ComplianceModel {
    /// Sweeney's thin slice: constant pair stiffness along the LOA, Hertz at the mean radius.
    ThinSlice,
    /// Weber-type variable stiffness (energy method + fillet foundation + Weber flattening)
    /// with a coupled body compliance across the face.
    #[default]
    Weber,
    /// `tooth-compliance/1` files (from FE or from the analytic generator).
    File,
}

/// How the local contact compliance depends on load.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactLaw {
    /// Linear: contact compliance fixed at a reference line load (the thesis' C_c at 70 Nm).
    #[default]
    Fixed,
    /// Nonlinear (Hertz, logarithmic in load): iterated to convergence per mesh position.
    Nonlinear,
}

/// Compliance source selection and its controls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComplianceSpec {
    #[serde(default)]
    pub model: ComplianceModel,
    /// `tooth-compliance/1` file of the pinion tooth (relative to the rig file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pinion_file: Option<PathBuf>,
    /// `tooth-compliance/1` file of the gear tooth (default: the pinion file, for equal gears).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gear_file: Option<PathBuf>,
    #[serde(default)]
    pub contact: ContactLaw,
    /// Torque [N m] at which a `fixed` analytic contact compliance is evaluated (default: the
    /// operating torque).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_torque_nm: Option<f64>,
    /// Thin slice: pair stiffness per unit face width [N/m per m of face] (default: ISO 6336 c'
    /// scaled by E / 206 GPa).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thin_slice_stiffness_n_per_m2: Option<f64>,
    /// Weber: decay length of the body coupling across the face [m] (default: tooth height
    /// 2.25 m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub face_coupling_length_m: Option<f64>,
    /// Weber: fraction of the body compliance that is local (uncoupled) across the face
    /// (default 0.4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub face_local_fraction: Option<f64>,
    /// Weber: extra compliance at a free face end, relative (default 0.15 = 15 % more compliant
    /// at the very edge, decaying over the coupling length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edge_softening: Option<f64>,
    /// Number of face slices (default 9).
    #[serde(default = "d9")]
    pub face_slices: usize,
    /// Global stiffness scale (calibration; compliance divided by it). Default 1.
    #[serde(default = "d1")]
    pub stiffness_scale: f64,
}

fn d9() -> usize {
    9
}

impl Default for ComplianceSpec {
    fn default() -> Self {
        ComplianceSpec {
            model: ComplianceModel::Weber,
            pinion_file: None,
            gear_file: None,
            contact: ContactLaw::Fixed,
            reference_torque_nm: None,
            thin_slice_stiffness_n_per_m2: None,
            face_coupling_length_m: None,
            face_local_fraction: None,
            edge_softening: None,
            face_slices: 9,
            stiffness_scale: 1.0,
        }
    }
}

/// Contact solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SolverMethod {
    /// Active-set solve of the contact problem (finite termination).
    #[default]
    Exact,
    /// The thesis' modified Nelder-Mead simplex on the tooth-pair loads (eqs. 6.2-6.8).
    Simplex,
}

/// Solver controls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    #[serde(default)]
    pub method: SolverMethod,
    /// Mesh positions per mesh cycle (default 256).
    #[serde(default = "d256")]
    pub positions_per_mesh: usize,
    /// Simplex: relative stopping tolerance on the objective (default 1e-10).
    #[serde(default = "dtol")]
    pub simplex_tolerance: f64,
    /// Simplex: maximum iterations per mesh position (default 2000).
    #[serde(default = "dmaxit")]
    pub simplex_max_iterations: usize,
}

fn d256() -> usize {
    256
}
fn dtol() -> f64 {
    1e-10
}
fn dmaxit() -> usize {
    2000
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec {
            method: SolverMethod::Exact,
            positions_per_mesh: 256,
            simplex_tolerance: 1e-10,
            simplex_max_iterations: 2000,
        }
    }
}

/// A rig file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigFile {
    pub format: String,
    #[serde(default)]
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    pub materials: BTreeMap<String, Material>,
    pub pinion: GearSpec,
    pub gear: GearSpec,
    pub operating: Operating,
    #[serde(default)]
    pub alignment: Alignment,
    #[serde(default)]
    pub compliance: ComplianceSpec,
    #[serde(default)]
    pub solver: SolverSpec,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub effects: Vec<Effect>,
}

/// A validated rig.
#[derive(Clone, Debug)]
pub struct Rig {
    pub file: RigFile,
    /// Where it was read from (relative compliance files resolve against its directory).
    pub path: Option<PathBuf>,
    pub geometry: PairGeometry,
    pub pinion_material: Material,
    pub gear_material: Material,
    /// The flank/pitch error tables and the alignment as effect terms.
    pub known_errors: Vec<Effect>,
}

impl Rig {
    /// Read and validate a rig file.
    pub fn load(path: &Path) -> Result<Rig, FormatError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FormatError::new(path, 0, format!("cannot read rig file: {e}")))?;
        Rig::from_toml_str(&text, path)
    }

    /// Parse and validate rig text (`path` names the file in messages and anchors relative
    /// compliance files).
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Rig, FormatError> {
        let file: RigFile = toml::from_str(text).map_err(|e| {
            let (line, col) = e.span().map(|s| line_col(text, s.start)).unwrap_or((0, 0));
            let msg = e.message().to_string();
            let mut fe = FormatError::new(path, line, msg);
            if col > 0 {
                fe = fe.at(col);
            }
            fe
        })?;
        Rig::from_file(file, text, Some(path))
    }

    /// Validate an already parsed rig (`text` is used to locate errors; may be empty).
    pub fn from_file(file: RigFile, text: &str, path: Option<&Path>) -> Result<Rig, FormatError> {
        let p = path.unwrap_or(Path::new("<rig>"));
        let fail = |key: &str, msg: String| -> FormatError {
            let (line, col) = locate_key(text, key);
            let mut fe = FormatError::new(p, line, format!("{key}: {msg}"));
            if col > 0 {
                fe = fe.at(col);
            }
            fe
        };
        if file.format != FORMAT {
            return Err(fail(
                "format",
                format!("expected \"{FORMAT}\", found \"{}\"", file.format),
            ));
        }
        for (name, m) in &file.materials {
            if !(m.youngs_modulus_pa.is_finite()
                && m.youngs_modulus_pa > 1e6
                && m.youngs_modulus_pa <= 1e13)
            {
                return Err(fail(
                    &format!("materials.{name}.youngs_modulus_pa"),
                    format!(
                        "{} Pa: must be in (1e6, 1e13] (pascals)",
                        m.youngs_modulus_pa
                    ),
                ));
            }
            if let Some(rho) = m.density_kg_per_m3 {
                if !(rho.is_finite() && rho > 1.0 && rho <= 1e5) {
                    return Err(fail(
                        &format!("materials.{name}.density_kg_per_m3"),
                        format!("{rho} kg/m^3: must be in (1, 1e5]"),
                    ));
                }
            }
            if !(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5) {
                return Err(fail(
                    &format!("materials.{name}.poisson_ratio"),
                    format!("{}: must be in (-1, 0.5)", m.poisson_ratio),
                ));
            }
        }
        let mat = |w: &str, g: &GearSpec| -> Result<Material, FormatError> {
            file.materials.get(&g.material).cloned().ok_or_else(|| {
                fail(
                    &format!("{w}.material"),
                    format!(
                        "\"{}\" is not defined under [materials] (defined: {})",
                        g.material,
                        file.materials
                            .keys()
                            .cloned()
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
        };
        let pinion_material = mat("pinion", &file.pinion)?;
        let gear_material = mat("gear", &file.gear)?;
        let geometry = PairGeometry::new(
            &file.pinion.data(),
            &file.gear.data(),
            file.operating.centre_distance_m,
        )
        .map_err(|GeometryError { field, message }| fail(&field, message))?;
        if !(file.operating.torque_nm.is_finite() && file.operating.torque_nm > 0.0) {
            return Err(fail(
                "operating.torque_nm",
                format!(
                    "{}: must be > 0 (the pinion drives)",
                    file.operating.torque_nm
                ),
            ));
        }
        limits::DRIVING_TORQUE_NM
            .check(file.operating.torque_nm)
            .map_err(|m| fail("operating.torque_nm", m))?;
        limits::RECORD_SPEED_HZ
            .check(file.operating.speed_hz)
            .map_err(|m| fail("operating.speed_hz", format!("{m} (0 = static)")))?;
        let c = &file.compliance;
        if !(1..=limits::MAX_FACE_SLICES).contains(&c.face_slices) {
            return Err(fail(
                "compliance.face_slices",
                format!(
                    "{}: expected 1..={}",
                    c.face_slices,
                    limits::MAX_FACE_SLICES
                ),
            ));
        }
        if !(c.stiffness_scale.is_finite() && c.stiffness_scale > 1e-6 && c.stiffness_scale < 1e6) {
            return Err(fail(
                "compliance.stiffness_scale",
                "must be in (1e-6, 1e6)".into(),
            ));
        }
        if c.model == ComplianceModel::File && c.pinion_file.is_none() {
            return Err(fail(
                "compliance.pinion_file",
                "model = \"file\" needs pinion_file (and gear_file unless the gears are equal)"
                    .into(),
            ));
        }
        for (k, v) in [
            ("compliance.reference_torque_nm", c.reference_torque_nm),
            (
                "compliance.thin_slice_stiffness_n_per_m2",
                c.thin_slice_stiffness_n_per_m2,
            ),
            (
                "compliance.face_coupling_length_m",
                c.face_coupling_length_m,
            ),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0 && v < 1e15) {
                    return Err(fail(k, format!("{v}: must be in (0, 1e15)")));
                }
            }
        }
        if let Some(f) = c.face_local_fraction {
            if !(0.0..=1.0).contains(&f) {
                return Err(fail(
                    "compliance.face_local_fraction",
                    "must be in [0, 1]".into(),
                ));
            }
        }
        if let Some(f) = c.edge_softening {
            if !(0.0..=5.0).contains(&f) {
                return Err(fail(
                    "compliance.edge_softening",
                    "must be in [0, 5]".into(),
                ));
            }
        }
        let s = &file.solver;
        if !(4..=limits::MAX_POSITIONS_PER_MESH).contains(&s.positions_per_mesh) {
            return Err(fail(
                "solver.positions_per_mesh",
                format!(
                    "{}: expected 4..={}",
                    s.positions_per_mesh,
                    limits::MAX_POSITIONS_PER_MESH
                ),
            ));
        }
        let (z1, z2) = (file.pinion.teeth, file.gear.teeth);
        limits::check_ste_positions(limits::basic_period_samples(s.positions_per_mesh, z1, z2))
            .map_err(|m| {
                fail(
                    "solver.positions_per_mesh",
                    format!("{} with {z1}:{z2} teeth: {m}", s.positions_per_mesh),
                )
            })?;
        if !(s.simplex_tolerance > 0.0 && s.simplex_tolerance < 1e-2) {
            return Err(fail(
                "solver.simplex_tolerance",
                "expected 0 < tol < 1e-2".into(),
            ));
        }
        let mut known = Vec::new();
        for (w, wheel, spec) in [
            ("pinion", Wheel::Pinion, &file.pinion),
            ("gear", Wheel::Gear, &file.gear),
        ] {
            let errs = errors_to_effects(&spec.errors, wheel, spec.teeth)
                .map_err(|(k, m)| fail(&format!("{w}.errors.{k}"), m))?;
            known.extend(errs);
        }
        let a = &file.alignment;
        if a.misalignment_m_per_m != 0.0 || a.centre_misalignment_m_per_m != 0.0 {
            let e = Effect::Misalignment {
                slope_m_per_m: a.misalignment_m_per_m,
                centre_slope_m_per_m: a.centre_misalignment_m_per_m,
            };
            e.validate()
                .map_err(|m| fail("alignment.misalignment_m_per_m", m))?;
            known.push(e);
        }
        for (i, e) in file.effects.iter().enumerate() {
            e.validate().map_err(|m| {
                let (line, _) = locate_array_table(text, "effects", i);
                FormatError::new(p, line, format!("effects[{i}] ({}): {m}", e.name()))
            })?;
            check_tooth_lists(e, file.pinion.teeth, file.gear.teeth).map_err(|m| {
                let (line, _) = locate_array_table(text, "effects", i);
                FormatError::new(p, line, format!("effects[{i}] ({}): {m}", e.name()))
            })?;
        }
        Ok(Rig {
            path: path.map(Path::to_path_buf),
            geometry,
            pinion_material,
            gear_material,
            known_errors: known,
            file,
        })
    }

    /// Known errors followed by the rig file's `[[effects]]`.
    pub fn all_effects(&self) -> Vec<Effect> {
        let mut v = self.known_errors.clone();
        v.extend(self.file.effects.iter().cloned());
        v
    }

    /// Resolve a compliance file path relative to the rig file.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            return p.to_path_buf();
        }
        match self.path.as_ref().and_then(|r| r.parent()) {
            Some(d) => d.join(p),
            None => p.to_path_buf(),
        }
    }

    /// Pinion torque [N m].
    pub fn torque_nm(&self) -> f64 {
        self.file.operating.torque_nm
    }

    /// Serialize back to TOML.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(&self.file)
    }
}

/// Check per-tooth lists of an effect against the tooth counts.
pub fn check_tooth_lists(e: &Effect, z1: u32, z2: u32) -> Result<(), String> {
    let want = |w: WheelSel| -> Option<usize> {
        match w {
            WheelSel::Pinion => Some(z1 as usize),
            WheelSel::Gear => Some(z2 as usize),
            WheelSel::Both => (z1 == z2).then_some(z1 as usize),
        }
    };
    let check = |name: &str, w: WheelSel, v: Option<&Vec<f64>>| -> Result<(), String> {
        if let Some(v) = v {
            match want(w) {
                Some(n) if v.len() == n => Ok(()),
                Some(n) => Err(format!("{name}: {} values given, expected {n} (one per tooth)", v.len())),
                None => Err(format!(
                    "{name}: per-tooth values need wheel = \"pinion\" or \"gear\" when the tooth counts differ"
                )),
            }
        } else {
            Ok(())
        }
    };
    match e {
        Effect::PitchErrorRandom {
            wheel, values_m, ..
        } => check("values_m", *wheel, values_m.as_ref()),
        Effect::AccumulatedPitch { wheel, values_m } => check("values_m", *wheel, Some(values_m)),
        Effect::ProfileSlope {
            wheel, per_tooth_m, ..
        }
        | Effect::ProfileCurvature {
            wheel, per_tooth_m, ..
        }
        | Effect::LeadSlope {
            wheel, per_tooth_m, ..
        } => check("per_tooth_m", *wheel, per_tooth_m.as_ref()),
        Effect::ToothDamage {
            tooth_index, wheel, ..
        } => {
            let n = match wheel {
                WheelSel::Gear => z2,
                WheelSel::Pinion => z1,
                WheelSel::Both => z1.min(z2),
            };
            if *tooth_index >= n {
                Err(format!("tooth_index {tooth_index}: expected 0..{}", n - 1))
            } else {
                Ok(())
            }
        }
        _ => Ok(()),
    }
}

fn errors_to_effects(
    e: &FlankErrors,
    wheel: Wheel,
    teeth: u32,
) -> Result<Vec<Effect>, (String, String)> {
    let w = match wheel {
        Wheel::Pinion => WheelSel::Pinion,
        Wheel::Gear => WheelSel::Gear,
    };
    let n = teeth as usize;
    let list = |k: &str, v: &Option<Vec<f64>>| -> Result<Option<Vec<f64>>, (String, String)> {
        match v {
            Some(v) if v.len() != n => Err((
                k.to_string(),
                format!("{} values given, expected {n} (one per tooth)", v.len()),
            )),
            Some(v) => Ok(Some(v.clone())),
            None => Ok(None),
        }
    };
    let mut out = Vec::new();
    let ps = list("profile_slope_per_tooth_m", &e.profile_slope_per_tooth_m)?;
    if e.profile_slope_m != 0.0 || ps.is_some() {
        out.push((
            "profile_slope_m",
            Effect::ProfileSlope {
                deviation_m: e.profile_slope_m,
                wheel: w,
                per_tooth_m: ps,
            },
        ));
    }
    let pf = list(
        "profile_fullness_per_tooth_m",
        &e.profile_fullness_per_tooth_m,
    )?;
    if e.profile_fullness_m != 0.0 || pf.is_some() {
        out.push((
            "profile_fullness_m",
            Effect::ProfileCurvature {
                fullness_m: e.profile_fullness_m,
                wheel: w,
                per_tooth_m: pf,
            },
        ));
    }
    if e.tip_relief_m != 0.0 {
        out.push((
            "tip_relief_m",
            Effect::TipRelief {
                amount_m: e.tip_relief_m,
                start_roll_fraction: e.tip_relief_start_roll_fraction.unwrap_or(0.6),
                wheel: w,
                shape: e.tip_relief_shape,
            },
        ));
    }
    let ls = list("lead_slope_per_tooth_m", &e.lead_slope_per_tooth_m)?;
    if e.lead_slope_m != 0.0 || ls.is_some() {
        out.push((
            "lead_slope_m",
            Effect::LeadSlope {
                deviation_m: e.lead_slope_m,
                wheel: w,
                per_tooth_m: ls,
            },
        ));
    }
    if e.lead_crowning_m != 0.0 {
        out.push((
            "lead_crowning_m",
            Effect::LeadCrowning {
                amount_m: e.lead_crowning_m,
                wheel: w,
            },
        ));
    }
    if e.runout_m != 0.0 {
        let amp = e.runout_m;
        let phase_rad = e.runout_phase_rad;
        out.push((
            "runout_m",
            match wheel {
                Wheel::Pinion => Effect::EccentricityPinion {
                    amplitude_m: amp,
                    phase_rad,
                },
                Wheel::Gear => Effect::EccentricityGear {
                    amplitude_m: amp,
                    phase_rad,
                },
            },
        ));
    }
    if let Some(v) = list("single_pitch_m", &e.single_pitch_m)? {
        out.push((
            "single_pitch_m",
            Effect::PitchErrorRandom {
                std_m: 0.0,
                wheel: w,
                seed: 1,
                values_m: Some(v),
            },
        ));
    }
    if let Some(v) = list("accumulated_pitch_m", &e.accumulated_pitch_m)? {
        out.push((
            "accumulated_pitch_m",
            Effect::AccumulatedPitch {
                wheel: w,
                values_m: v,
            },
        ));
    }
    let mut effects = Vec::with_capacity(out.len());
    for (k, eff) in out {
        eff.validate().map_err(|m| (k.to_string(), m))?;
        effects.push(eff);
    }
    Ok(effects)
}

/// 1-based (line, column) of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|i| offset - i).unwrap_or(offset + 1);
    (line, col)
}

/// Locate a dotted key (`pinion.errors.profile_slope_m`) in TOML text: the line of `key =`
/// under the matching `[table]` header; else the table header; else (0, 0).
pub fn locate_key(text: &str, dotted: &str) -> (usize, usize) {
    let (table, key) = match dotted.rsplit_once('.') {
        Some((t, k)) => (t, k),
        None => ("", dotted),
    };
    let mut current = String::new();
    let mut header_line = (0, 0);
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim_start();
        if let Some(h) = line.strip_prefix('[') {
            let h = h.trim_start_matches('[');
            let name = h.split(']').next().unwrap_or("").trim();
            current = name.to_string();
            if current == table {
                header_line = (i + 1, 1);
            }
            continue;
        }
        if current == table {
            if let Some(rest) = line.strip_prefix(key) {
                if rest.trim_start().starts_with('=') {
                    return (i + 1, raw.len() - line.len() + 1);
                }
            }
        }
        // Dotted keys at the root, e.g. `pinion.teeth = 32`.
        if current.is_empty() && !table.is_empty() {
            if let Some(rest) = line.strip_prefix(dotted) {
                if rest.trim_start().starts_with('=') {
                    return (i + 1, raw.len() - line.len() + 1);
                }
            }
        }
    }
    header_line
}

/// Line of the i-th `[[name]]` header.
pub fn locate_array_table(text: &str, name: &str, index: usize) -> (usize, usize) {
    let want = format!("[[{name}]]");
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim().starts_with(&want))
        .nth(index)
        .map(|(i, _)| (i + 1, 1))
        .unwrap_or((0, 0))
}

#[cfg(test)]
mod tests {
    use super::*;

    const RIG: &str = r#"
format = "gearfe-rig/1"
name = "test"
[materials.steel]
youngs_modulus_pa = 210e9
poisson_ratio = 0.3
[pinion]
teeth = 32
module_m = 3.0788e-3
face_width_m = 0.0235
material = "steel"
[pinion.errors]
profile_slope_m = 4e-6
profile_fullness_m = 2e-6
[gear]
teeth = 32
module_m = 3.0788e-3
face_width_m = 0.0235
material = "steel"
[operating]
torque_nm = 40.0
[[effects]]
effect = "tip_relief"
amount_m = 1e-5
"#;

    #[test]
    fn parses_and_turns_errors_into_effects() {
        let r = Rig::from_toml_str(RIG, Path::new("t.toml")).unwrap();
        assert_eq!(r.known_errors.len(), 2);
        assert_eq!(r.all_effects().len(), 3);
        assert!((r.geometry.contact_ratio - 1.668).abs() < 1e-3);
        // Round trip through TOML.
        let t = r.to_toml().unwrap();
        let r2 = Rig::from_toml_str(&t, Path::new("t2.toml")).unwrap();
        assert_eq!(r2.file, r.file);
    }

    #[test]
    fn errors_carry_line_column_and_key() {
        let bad = RIG.replace("teeth = 32\nmodule_m = 3.0788e-3\nface_width_m = 0.0235\nmaterial = \"steel\"\n[pinion.errors]", "teeth = 3\nmodule_m = 3.0788e-3\nface_width_m = 0.0235\nmaterial = \"steel\"\n[pinion.errors]");
        let e = Rig::from_toml_str(&bad, Path::new("t.toml")).unwrap_err();
        assert_eq!(e.line, 8, "{e}");
        assert!(e.message.starts_with("pinion.teeth"), "{e}");
        let bad = RIG.replace("profile_fullness_m", "profile_fulness_m");
        let e = Rig::from_toml_str(&bad, Path::new("t.toml")).unwrap_err();
        assert_eq!(e.line, 14, "{e}");
        assert!(e.message.contains("profile_fulness_m"), "{e}");
        let bad = RIG.replace(
            "material = \"steel\"\n[operating]",
            "material = \"brass\"\n[operating]",
        );
        let e = Rig::from_toml_str(&bad, Path::new("t.toml")).unwrap_err();
        assert!(e.message.contains("gear.material") && e.line == 19, "{e}");
        let bad = RIG.replace("amount_m = 1e-5", "amount_m = -1e-5");
        let e = Rig::from_toml_str(&bad, Path::new("t.toml")).unwrap_err();
        assert!(e.message.contains("effects[0]") && e.line == 22, "{e}");
    }

    #[test]
    fn per_tooth_lists_must_have_one_value_per_tooth() {
        let bad = RIG.replace(
            "profile_fullness_m = 2e-6",
            "profile_fullness_m = 2e-6\nsingle_pitch_m = [1e-6, 2e-6]",
        );
        let e = Rig::from_toml_str(&bad, Path::new("t.toml")).unwrap_err();
        assert!(e.message.contains("pinion.errors.single_pitch_m"), "{e}");
        assert_eq!(e.line, 15);
    }
}
