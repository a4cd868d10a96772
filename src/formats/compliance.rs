//! `tooth-compliance/1`: tooth body compliance matrix and contact compliance vector (JSON), the
//! contract between the FE side (`gearfe compliance`, writer) and the static TE solver (reader).
//! Layout exactly as `../shared/formats/compliance.md`; extra keys are allowed and ignored.
//!
//! Meanings fixed here (the spec leaves them to the implementation):
//! - `points[i]`: a load point on the loaded flank of **this file's** tooth. `radius_m` is the
//!   authoritative profile coordinate (the solver interpolates in radius); `roll_angle_deg` is
//!   the roll angle on the tooth's own base circle, `sqrt(r^2 - r_b^2) / r_b` in degrees, and is
//!   checked for consistency (a 2 % mismatch is reported as a warning, not used).
//!   `face_position_m` runs from 0 to the face width. For the solver the points must form a
//!   full grid (every radius at every face position).
//! - `body_compliance_m_per_n[i][j]`: displacement [m] at point i's mid-plane counterpart, in
//!   the direction of a unit normal force [N] at point j (thesis eq. 3.6). The solver uses the
//!   symmetric part (Maxwell-Betti reciprocity; FE matrices are symmetric to round-off).
//! - `contact.compliance_m_per_n[k]`: local (Hertzian) compliance of this tooth at
//!   `contact.roll_angle_deg[k]` (same roll angle definition), as the approach [m] between the
//!   contact point and its mid-plane point divided by the line load [N/m], i.e. the compliance
//!   of a 1 m wide strip: a face slice of width dy carrying P [N] deflects `c P / dy`. It is the
//!   secant value at `contact.line_load_n_per_m`.
//! - Optional nonlinearity: `contact.line_loads_n_per_m` (increasing, length L) and
//!   `contact.deflection_m` (one row of L approaches [m] per roll angle). When present the
//!   solver can use the load-dependent law; otherwise the contact compliance is linear.
//! - Optional rim coupling (an extra key, gearfe's): `neighbour_body_compliance_m_per_n`, an
//!   object with keys `"+1"` and/or `"-1"`, each n x n: row i = displacement [m] of the
//!   **neighbour tooth's** mid-plane point i along that tooth's own load normal, column j = a
//!   unit normal force [N] at this tooth's point j. `+1` is the neighbour on the loaded flank's
//!   side (its loaded flank meets a given line of action at a roll angle one angular pitch
//!   larger, i.e. nearer its tip), `-1` the other. The static TE solver couples adjacent pairs
//!   in contact with it (independent pairs without it, as the thesis' eq. 3.1).

// Negated comparisons (`!(x > 0.0)`) are deliberate: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]

use super::FormatError;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const FORMAT: &str = "tooth-compliance/1";

/// Gear data of the tooth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ComplianceGear {
    pub teeth: u32,
    pub module_m: f64,
    pub pressure_angle_deg: f64,
    pub face_width_m: f64,
    pub addendum_coeff: f64,
    pub dedendum_coeff: f64,
    pub profile_shift_coeff: f64,
}

/// Elastic constants used to compute the file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ComplianceMaterial {
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
}

/// One flank load point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CompliancePoint {
    pub id: u32,
    pub roll_angle_deg: f64,
    pub radius_m: f64,
    pub face_position_m: f64,
}

/// Local contact compliance along the profile.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactCompliance {
    pub roll_angle_deg: Vec<f64>,
    pub line_load_n_per_m: f64,
    pub compliance_m_per_n: Vec<f64>,
    pub method: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line_loads_n_per_m: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deflection_m: Option<Vec<Vec<f64>>>,
}

/// Where the numbers came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub engine: String,
    pub version: String,
    pub deck: String,
    pub mesh: String,
    pub elements: u64,
    pub dofs: u64,
    pub created_utc: String,
    /// Optional (extra keys): the deck of the contact table when it comes from separate
    /// models (e.g. the 2D gap-contact deck of one position), their element total over all
    /// positions and the number of solves. `deck` / `elements` / `dofs` are the body model's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_deck: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_elements: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_solves: Option<u64>,
}

/// A `tooth-compliance/1` document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ToothComplianceFile {
    pub format: String,
    pub gear: ComplianceGear,
    pub material: ComplianceMaterial,
    pub points: Vec<CompliancePoint>,
    pub body_compliance_m_per_n: Vec<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neighbour_body_compliance_m_per_n:
        Option<std::collections::BTreeMap<String, Vec<Vec<f64>>>>,
    pub contact: ContactCompliance,
    pub provenance: Provenance,
}

/// The points arranged as a profile x face grid.
#[derive(Clone, Debug, PartialEq)]
pub struct PointGrid {
    /// Distinct radii, increasing [m].
    pub radii_m: Vec<f64>,
    /// Distinct face positions, increasing [m].
    pub face_m: Vec<f64>,
    /// `index[a][f]` = row of the point at radius a, face position f.
    pub index: Vec<Vec<usize>>,
}

impl ToothComplianceFile {
    /// Read and validate. Returns the document and warnings.
    pub fn read(path: &Path) -> Result<(ToothComplianceFile, Vec<String>), FormatError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FormatError::new(path, 0, format!("cannot read file: {e}")))?;
        Self::parse(path, &text)
    }

    /// Parse and validate text (`path` for messages).
    pub fn parse(
        path: &Path,
        text: &str,
    ) -> Result<(ToothComplianceFile, Vec<String>), FormatError> {
        let doc: ToothComplianceFile = serde_json::from_str(text).map_err(|e| {
            let mut fe = FormatError::new(path, e.line(), e.to_string());
            if e.column() > 0 {
                fe = fe.at(e.column());
            }
            fe
        })?;
        let warnings = doc.validate(path, text)?;
        Ok((doc, warnings))
    }

    /// Check the content; `text` (may be empty) locates keys for messages.
    pub fn validate(&self, path: &Path, text: &str) -> Result<Vec<String>, FormatError> {
        let at = |key: &str, msg: String| FormatError::new(path, key_line(text, key), msg);
        if self.format != FORMAT {
            return Err(at(
                "format",
                format!("format: expected \"{FORMAT}\", found \"{}\"", self.format),
            ));
        }
        let g = &self.gear;
        if g.teeth < 5 || !(g.module_m > 0.0 && g.module_m < 1.0) || !(g.face_width_m > 0.0) {
            return Err(at(
                "gear",
                "gear: teeth >= 5, 0 < module_m < 1 (metres) and face_width_m > 0 expected".into(),
            ));
        }
        if !(self.material.youngs_modulus_pa > 1e6)
            || !(self.material.poisson_ratio > -1.0 && self.material.poisson_ratio < 0.5)
        {
            return Err(at(
                "material",
                "material: youngs_modulus_pa > 1e6 (Pa) and -1 < poisson_ratio < 0.5 expected"
                    .into(),
            ));
        }
        let n = self.points.len();
        if n == 0 {
            return Err(at("points", "points: at least one point is needed".into()));
        }
        let mut warnings = Vec::new();
        let mut ids = std::collections::BTreeSet::new();
        // Base radius from the gear data (transverse = normal for spur).
        let r = g.module_m * g.teeth as f64 / 2.0;
        let rb = r * g.pressure_angle_deg.to_radians().cos();
        for (i, p) in self.points.iter().enumerate() {
            if !ids.insert(p.id) {
                return Err(at("points", format!("points[{i}]: duplicate id {}", p.id)));
            }
            let ok = p.radius_m.is_finite()
                && p.radius_m > 0.0
                && p.face_position_m.is_finite()
                && p.face_position_m >= -1e-9
                && p.face_position_m <= g.face_width_m * (1.0 + 1e-9) + 1e-12
                && p.roll_angle_deg.is_finite();
            if !ok {
                return Err(at(
                    "points",
                    format!(
                        "points[{i}] (id {}): radius_m > 0 and 0 <= face_position_m <= face width expected",
                        p.id
                    ),
                ));
            }
            if p.radius_m > rb {
                let roll = ((p.radius_m.powi(2) - rb * rb).sqrt() / rb).to_degrees();
                if (roll - p.roll_angle_deg).abs() > 0.02 * roll.abs().max(1.0) {
                    warnings.push(format!(
                        "{}: points[{i}] (id {}): roll_angle_deg {} differs from {roll:.3} deg implied by radius_m; radius_m is used",
                        path.display(),
                        p.id,
                        p.roll_angle_deg
                    ));
                }
            }
        }
        let c = &self.body_compliance_m_per_n;
        if c.len() != n || c.iter().any(|row| row.len() != n) {
            return Err(at(
                "body_compliance_m_per_n",
                format!(
                    "body_compliance_m_per_n: expected {n} x {n} (one row and column per point)"
                ),
            ));
        }
        let mut max_asym: f64 = 0.0;
        for i in 0..n {
            if !(c[i][i] > 0.0 && c[i][i].is_finite()) {
                return Err(at(
                    "body_compliance_m_per_n",
                    format!(
                        "body_compliance_m_per_n[{i}][{i}] = {}: diagonal must be positive",
                        c[i][i]
                    ),
                ));
            }
            for j in 0..n {
                if !c[i][j].is_finite() {
                    return Err(at(
                        "body_compliance_m_per_n",
                        format!("body_compliance_m_per_n[{i}][{j}]: not finite"),
                    ));
                }
                let scale = (c[i][i] * c[j][j]).sqrt();
                max_asym = max_asym.max((c[i][j] - c[j][i]).abs() / scale);
            }
        }
        if let Some(nb) = &self.neighbour_body_compliance_m_per_n {
            for (key, m) in nb {
                let key_ok = key == "+1" || key == "-1";
                if !key_ok {
                    return Err(at(
                        "neighbour_body_compliance_m_per_n",
                        format!(
                            "neighbour_body_compliance_m_per_n: key \"{key}\": expected \"+1\" or \"-1\""
                        ),
                    ));
                }
                if m.len() != n
                    || m.iter()
                        .any(|row| row.len() != n || row.iter().any(|v| !v.is_finite()))
                {
                    return Err(at(
                        "neighbour_body_compliance_m_per_n",
                        format!(
                            "neighbour_body_compliance_m_per_n[\"{key}\"]: expected {n} x {n} finite values"
                        ),
                    ));
                }
            }
        }
        if max_asym > 0.02 {
            warnings.push(format!(
                "{}: body_compliance_m_per_n is not symmetric (max relative asymmetry {max_asym:.3}); its symmetric part is used",
                path.display()
            ));
        }
        let k = &self.contact;
        let m = k.roll_angle_deg.len();
        if m == 0 || k.compliance_m_per_n.len() != m {
            return Err(at(
                "contact",
                format!(
                    "contact: roll_angle_deg ({m}) and compliance_m_per_n ({}) must have the same, non-zero length",
                    k.compliance_m_per_n.len()
                ),
            ));
        }
        if k.roll_angle_deg.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(at(
                "roll_angle_deg",
                "contact.roll_angle_deg must be strictly increasing".into(),
            ));
        }
        if k.compliance_m_per_n
            .iter()
            .any(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(at(
                "compliance_m_per_n",
                "contact.compliance_m_per_n: values must be finite and >= 0".into(),
            ));
        }
        if !(k.line_load_n_per_m.is_finite() && k.line_load_n_per_m > 0.0) {
            return Err(at(
                "line_load_n_per_m",
                "contact.line_load_n_per_m must be > 0".into(),
            ));
        }
        match (&k.line_loads_n_per_m, &k.deflection_m) {
            (None, None) => {}
            (Some(l), Some(d)) => {
                if l.is_empty() || l.windows(2).any(|w| !(w[1] > w[0])) || l[0] <= 0.0 {
                    return Err(at(
                        "line_loads_n_per_m",
                        "contact.line_loads_n_per_m must be positive and strictly increasing"
                            .into(),
                    ));
                }
                if d.len() != m || d.iter().any(|row| row.len() != l.len()) {
                    return Err(at(
                        "deflection_m",
                        format!(
                            "contact.deflection_m: expected {m} rows (one per roll angle) of {} values (one per line load)",
                            l.len()
                        ),
                    ));
                }
                if d.iter().flatten().any(|v| !(v.is_finite() && *v >= 0.0)) {
                    return Err(at(
                        "deflection_m",
                        "contact.deflection_m: values must be finite and >= 0".into(),
                    ));
                }
            }
            _ => {
                return Err(at(
                    "contact",
                    "contact: line_loads_n_per_m and deflection_m must be given together".into(),
                ))
            }
        }
        Ok(warnings)
    }

    /// Arrange the points as a radius x face grid (required by the static TE solver).
    pub fn grid(&self) -> Result<PointGrid, String> {
        let tol = 1e-9;
        let mut radii: Vec<f64> = Vec::new();
        let mut face: Vec<f64> = Vec::new();
        for p in &self.points {
            if !radii.iter().any(|r| (r - p.radius_m).abs() < tol) {
                radii.push(p.radius_m);
            }
            if !face.iter().any(|f| (f - p.face_position_m).abs() < tol) {
                face.push(p.face_position_m);
            }
        }
        radii.sort_by(f64::total_cmp);
        face.sort_by(f64::total_cmp);
        if radii.len() * face.len() != self.points.len() {
            return Err(format!(
                "points do not form a full grid: {} radii x {} face positions != {} points",
                radii.len(),
                face.len(),
                self.points.len()
            ));
        }
        let mut index = vec![vec![usize::MAX; face.len()]; radii.len()];
        for (i, p) in self.points.iter().enumerate() {
            let a = radii.iter().position(|r| (r - p.radius_m).abs() < tol);
            let f = face
                .iter()
                .position(|f| (f - p.face_position_m).abs() < tol);
            if let (Some(a), Some(f)) = (a, f) {
                if index[a][f] != usize::MAX {
                    return Err(format!(
                        "two points at radius {} m, face {} m",
                        p.radius_m, p.face_position_m
                    ));
                }
                index[a][f] = i;
            }
        }
        Ok(PointGrid {
            radii_m: radii,
            face_m: face,
            index,
        })
    }

    /// Pretty JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Write atomically.
    pub fn write(&self, path: &Path) -> Result<(), crate::fsio::WriteError> {
        crate::fsio::write_file(path, self.to_json().as_bytes())
    }
}

/// 1-based line of the first occurrence of `"key"` in JSON text (0 if absent).
fn key_line(text: &str, key: &str) -> usize {
    let pat = format!("\"{key}\"");
    text.find(&pat)
        .map(|off| text[..off].matches('\n').count() + 1)
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> ToothComplianceFile {
        let rb = 3.0788e-3 * 32.0 / 2.0 * 20f64.to_radians().cos();
        let radii = [0.0470, 0.0500];
        let face = [0.0, 0.0235];
        let mut points = Vec::new();
        for (a, r) in radii.iter().enumerate() {
            for (f, y) in face.iter().enumerate() {
                points.push(CompliancePoint {
                    id: (a * 2 + f + 1) as u32,
                    roll_angle_deg: ((r * r - rb * rb).sqrt() / rb).to_degrees(),
                    radius_m: *r,
                    face_position_m: *y,
                });
            }
        }
        let n = points.len();
        let mut c = vec![vec![1e-10; n]; n];
        for (i, row) in c.iter_mut().enumerate() {
            row[i] = 4e-10;
        }
        ToothComplianceFile {
            format: FORMAT.into(),
            gear: ComplianceGear {
                teeth: 32,
                module_m: 3.0788e-3,
                pressure_angle_deg: 20.0,
                face_width_m: 0.0235,
                addendum_coeff: 1.0,
                dedendum_coeff: 1.25,
                profile_shift_coeff: 0.0,
            },
            material: ComplianceMaterial {
                youngs_modulus_pa: 210e9,
                poisson_ratio: 0.3,
            },
            points,
            body_compliance_m_per_n: c,
            neighbour_body_compliance_m_per_n: None,
            contact: ContactCompliance {
                roll_angle_deg: vec![10.0, 30.0],
                line_load_n_per_m: 36700.0,
                compliance_m_per_n: vec![2e-11, 1.5e-11],
                method: "hertz-weber".into(),
                line_loads_n_per_m: None,
                deflection_m: None,
            },
            provenance: Provenance {
                engine: "gearfe".into(),
                version: "0.1.0".into(),
                deck: "".into(),
                mesh: "analytic".into(),
                elements: 0,
                dofs: 0,
                created_utc: "2024-01-01T00:00:00Z".into(),
                contact_deck: None,
                contact_elements: None,
                contact_solves: None,
            },
        }
    }

    #[test]
    fn roundtrip_and_grid() {
        let d = sample();
        let text = d.to_json();
        let (back, w) = ToothComplianceFile::parse(Path::new("c.json"), &text).unwrap();
        assert_eq!(back, d);
        assert!(w.is_empty(), "{w:?}");
        let g = back.grid().unwrap();
        assert_eq!(g.radii_m.len(), 2);
        assert_eq!(g.index[1][0], 2);
    }

    #[test]
    fn errors_name_the_field_and_line() {
        let d = sample();
        let text = d.to_json().replace(
            "\"compliance_m_per_n\": [\n      2e-11,",
            "\"compliance_m_per_n\": [\n      -2e-11,",
        );
        let e = ToothComplianceFile::parse(Path::new("c.json"), &text).unwrap_err();
        assert!(e.message.contains("compliance_m_per_n"), "{e}");
        assert!(e.line > 1);
        let mut bad = d.clone();
        bad.body_compliance_m_per_n.pop();
        let e = ToothComplianceFile::parse(Path::new("c.json"), &bad.to_json()).unwrap_err();
        assert!(e.message.contains("4 x 4"), "{e}");
        let text = d.to_json().replace("\"provenance\"", "\"provenanc\"");
        let e = ToothComplianceFile::parse(Path::new("c.json"), &text).unwrap_err();
        assert!(e.message.contains("provenance"), "{e}");
    }

    #[test]
    fn neighbour_coupling_is_checked_and_round_trips() {
        let mut d = sample();
        let m = vec![vec![1e-11; 4]; 4];
        let mut nb = std::collections::BTreeMap::new();
        nb.insert("+1".to_string(), m.clone());
        d.neighbour_body_compliance_m_per_n = Some(nb.clone());
        let (back, _) = ToothComplianceFile::parse(Path::new("c.json"), &d.to_json()).unwrap();
        assert_eq!(back.neighbour_body_compliance_m_per_n, Some(nb.clone()));
        // A key other than +1 / -1, and a wrong size, are errors naming the key and its line.
        let mut bad = d.clone();
        bad.neighbour_body_compliance_m_per_n = Some([("+2".to_string(), m.clone())].into());
        let e = ToothComplianceFile::parse(Path::new("c.json"), &bad.to_json()).unwrap_err();
        assert!(e.message.contains("\"+2\""), "{e}");
        assert!(e.line > 1);
        let mut bad = d.clone();
        let mut short = nb;
        short.get_mut("+1").unwrap().pop();
        bad.neighbour_body_compliance_m_per_n = Some(short);
        let e = ToothComplianceFile::parse(Path::new("c.json"), &bad.to_json()).unwrap_err();
        assert!(e.message.contains("4 x 4"), "{e}");
    }

    #[test]
    fn extra_keys_are_ignored() {
        let text = sample()
            .to_json()
            .replacen("{", "{\n  \"comment\": \"made by hand\",", 1);
        assert!(ToothComplianceFile::parse(Path::new("c.json"), &text).is_ok());
    }
}
