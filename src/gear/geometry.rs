//! Spur (and helical-ready) gear pair geometry: radii, path and lines of contact, contact ratio,
//! base pitch, roll angles and the basic (hunting-tooth) mesh period.
//!
//! Conventions (SI throughout):
//! - The line of action (LOA) runs from T1, the tangent point on the pinion base circle, to T2 on
//!   the gear base circle. A contact point is located by `s`, its distance from T1 along the LOA
//!   [m]. The pinion drives: as the pinion turns by `d theta`, every contact point moves by
//!   `r_b1 d theta` towards T2.
//! - Contact starts at A (`s_start`, the gear tip circle cuts the LOA) and ends at E (`s_end`,
//!   the pinion tip circle cuts the LOA). The pinion's active profile runs from its start of
//!   active profile (SAP, at A) to its tip (at E); the gear's from its SAP (at E) to its tip
//!   (at A).
//! - Roll angle of a flank point on wheel w = its distance from that wheel's base tangent point
//!   divided by that wheel's base radius (= tan of the pressure angle at that radius) [rad].
//! - Mesh position: pinion angle `theta` [rad]; mesh `k` (any integer) is the pair of pinion tooth
//!   `k mod z1` and gear tooth `k mod z2`, and its contact point on the face slice at axial
//!   position `y` is `s = s_start + r_b1 theta - k p_b + y tan(beta_b)`. So mesh phase 0 is the
//!   instant pinion tooth 0 enters contact at A (for helical gears: at the face end y = 0).
//! - Helical gears: transverse quantities from the normal module and pressure angle; contact
//!   lines are inclined across the face at the base helix angle. The face is discretised into
//!   slices, each with its own roll offset ([`PairGeometry::slice_roll_offset_m`]).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The data defining one gear (as in a rig file). Lengths in metres, angles in degrees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearData {
    /// Number of teeth.
    pub teeth: u32,
    /// Normal module [m].
    pub module_m: f64,
    /// Normal pressure angle [deg].
    #[serde(default = "default_pressure_angle")]
    pub pressure_angle_deg: f64,
    /// Face width [m].
    pub face_width_m: f64,
    /// Addendum coefficient h_a / m (default 1.0).
    #[serde(default = "one")]
    pub addendum_coeff: f64,
    /// Dedendum coefficient h_f / m (default 1.25).
    #[serde(default = "default_dedendum")]
    pub dedendum_coeff: f64,
    /// Profile shift coefficient x (default 0).
    #[serde(default)]
    pub profile_shift_coeff: f64,
    /// Tip radius [m]; default r + m (h_a + x).
    #[serde(default)]
    pub tip_radius_m: Option<f64>,
    /// Root radius [m]; default r - m (h_f - x).
    #[serde(default)]
    pub root_radius_m: Option<f64>,
    /// Helix angle at the reference circle [deg] (0 = spur). Mating gears have opposite hands;
    /// give the same magnitude on both.
    #[serde(default)]
    pub helix_angle_deg: f64,
    /// Bore (or hub) radius of the gear blank [m], used by the analytic gear-body
    /// (fillet-foundation) compliance; default 0.5 x root radius.
    #[serde(default)]
    pub bore_radius_m: Option<f64>,
}

fn default_pressure_angle() -> f64 {
    20.0
}
fn one() -> f64 {
    1.0
}
fn default_dedendum() -> f64 {
    1.25
}

impl GearData {
    /// A standard full-depth spur gear.
    pub fn standard(teeth: u32, module_m: f64, face_width_m: f64) -> Self {
        GearData {
            teeth,
            module_m,
            pressure_angle_deg: 20.0,
            face_width_m,
            addendum_coeff: 1.0,
            dedendum_coeff: 1.25,
            profile_shift_coeff: 0.0,
            tip_radius_m: None,
            root_radius_m: None,
            helix_angle_deg: 0.0,
            bore_radius_m: None,
        }
    }
}

/// Which wheel of the pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Wheel {
    #[default]
    Pinion,
    Gear,
}

impl Wheel {
    pub fn as_str(self) -> &'static str {
        match self {
            Wheel::Pinion => "pinion",
            Wheel::Gear => "gear",
        }
    }
}

/// Derived geometry of one wheel [m, rad].
#[derive(Clone, Debug, PartialEq)]
pub struct WheelGeometry {
    pub teeth: u32,
    /// Normal module [m].
    pub module_m: f64,
    /// Transverse module [m].
    pub transverse_module_m: f64,
    /// Reference (pitch) radius r = m_t z / 2 [m].
    pub pitch_radius_m: f64,
    /// Base radius r_b = r cos(alpha_t) [m].
    pub base_radius_m: f64,
    pub tip_radius_m: f64,
    pub root_radius_m: f64,
    pub bore_radius_m: f64,
    pub face_width_m: f64,
    pub profile_shift_coeff: f64,
    pub addendum_coeff: f64,
    pub dedendum_coeff: f64,
    /// Transverse pressure angle at the reference circle [rad].
    pub transverse_pressure_angle_rad: f64,
    /// Normal pressure angle [rad].
    pub normal_pressure_angle_rad: f64,
    /// Helix angle [rad].
    pub helix_angle_rad: f64,
}

impl WheelGeometry {
    /// Half tooth thickness angle at radius r (involute part, r >= r_b) [rad]:
    /// psi(r) = pi/(2z) + 2 x tan(alpha_t)/z + inv(alpha_t) - inv(alpha_r).
    pub fn half_tooth_angle(&self, r: f64) -> f64 {
        let z = self.teeth as f64;
        let at = self.transverse_pressure_angle_rad;
        let ar = (self.base_radius_m / r.max(self.base_radius_m))
            .clamp(-1.0, 1.0)
            .acos();
        PI / (2.0 * z) + 2.0 * self.profile_shift_coeff * at.tan() / z + involute(at) - involute(ar)
    }
    /// Roll angle at radius r [rad] (0 below the base circle).
    pub fn roll_angle_at_radius(&self, r: f64) -> f64 {
        let rb = self.base_radius_m;
        if r <= rb {
            0.0
        } else {
            (r * r - rb * rb).sqrt() / rb
        }
    }
}

/// inv(a) = tan(a) - a.
pub fn involute(a: f64) -> f64 {
    a.tan() - a
}

/// Inverse involute by Newton iteration (0 <= inv < about 1.5).
pub fn inverse_involute(inv: f64) -> f64 {
    let mut a = (3.0 * inv).cbrt().min(1.4);
    for _ in 0..50 {
        let f = involute(a) - inv;
        let d = a.tan().powi(2);
        if d <= 0.0 {
            break;
        }
        let step = f / d;
        a -= step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    a
}

/// Geometry errors with the field at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct GeometryError {
    /// Dotted key, e.g. `pinion.teeth`.
    pub field: String,
    pub message: String,
}

fn gerr(field: impl Into<String>, message: impl Into<String>) -> GeometryError {
    GeometryError {
        field: field.into(),
        message: message.into(),
    }
}

/// Greatest common divisor.
pub fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Derived geometry of a gear pair (pinion drives).
#[derive(Clone, Debug, PartialEq)]
pub struct PairGeometry {
    pub pinion: WheelGeometry,
    pub gear: WheelGeometry,
    /// Operating centre distance [m].
    pub centre_distance_m: f64,
    /// Operating transverse pressure angle [rad].
    pub operating_pressure_angle_rad: f64,
    /// Length T1 T2 of the line of action between the base tangent points [m].
    pub loa_length_m: f64,
    /// Start of contact A, distance from T1 [m].
    pub s_start_m: f64,
    /// End of contact E, distance from T1 [m].
    pub s_end_m: f64,
    /// Pitch point, distance from T1 [m].
    pub s_pitch_m: f64,
    /// Transverse base pitch p_b = 2 pi r_b1 / z1 [m].
    pub base_pitch_m: f64,
    /// Transverse contact ratio eps_alpha = (s_end - s_start) / p_b.
    pub contact_ratio: f64,
    /// Overlap ratio eps_beta = b tan(beta_b) / p_b (0 for spur).
    pub overlap_ratio: f64,
    /// Effective face width (the smaller of the two) [m].
    pub face_width_m: f64,
    /// Base helix angle [rad].
    pub base_helix_angle_rad: f64,
}

impl PairGeometry {
    /// Build and check the pair geometry. `centre_distance_m`: operating centre distance (None:
    /// the zero-backlash distance from the profile shifts).
    pub fn new(
        pinion: &GearData,
        gear: &GearData,
        centre_distance_m: Option<f64>,
    ) -> Result<Self, GeometryError> {
        let p = wheel(pinion, "pinion")?;
        let g = wheel(gear, "gear")?;
        if (p.module_m - g.module_m).abs() > 1e-9 * p.module_m {
            return Err(gerr("gear.module_m", "pinion and gear modules differ"));
        }
        if (p.normal_pressure_angle_rad - g.normal_pressure_angle_rad).abs() > 1e-12 {
            return Err(gerr(
                "gear.pressure_angle_deg",
                "pinion and gear pressure angles differ",
            ));
        }
        if (p.helix_angle_rad - g.helix_angle_rad).abs() > 1e-12 {
            return Err(gerr(
                "gear.helix_angle_deg",
                "pinion and gear helix angles differ in magnitude",
            ));
        }
        let (z1, z2) = (p.teeth as f64, g.teeth as f64);
        let at = p.transverse_pressure_angle_rad;
        let a0 = (p.pitch_radius_m + g.pitch_radius_m).max(0.0);
        // Zero-backlash operating pressure angle for the profile shifts (transverse).
        let inv_w = involute(at)
            + 2.0
                * (p.profile_shift_coeff + g.profile_shift_coeff)
                * p.normal_pressure_angle_rad.tan()
                / (z1 + z2);
        let (aw, alpha_w) = match centre_distance_m {
            Some(a) => {
                if !(a.is_finite() && a > 0.0) {
                    return Err(gerr("operating.centre_distance_m", "must be > 0"));
                }
                let c = (p.base_radius_m + g.base_radius_m) / a;
                if c >= 1.0 {
                    return Err(gerr(
                        "operating.centre_distance_m",
                        format!(
                            "{a} m is not larger than the sum of the base radii {} m",
                            p.base_radius_m + g.base_radius_m
                        ),
                    ));
                }
                (a, c.acos())
            }
            None => {
                let aw_ = inverse_involute(inv_w);
                (a0 * at.cos() / aw_.cos(), aw_)
            }
        };
        let loa = aw * alpha_w.sin();
        let s_end = (p.tip_radius_m.powi(2) - p.base_radius_m.powi(2)).sqrt();
        let s_start = loa - (g.tip_radius_m.powi(2) - g.base_radius_m.powi(2)).sqrt();
        if s_start <= 0.0 {
            return Err(gerr(
                "gear.tip_radius_m",
                format!(
                    "the gear tip reaches beyond the pinion base tangent point (start of contact \
                     {:.4} mm before T1): involute interference",
                    -s_start * 1e3
                ),
            ));
        }
        if s_end >= loa {
            return Err(gerr(
                "pinion.tip_radius_m",
                "the pinion tip reaches beyond the gear base tangent point: involute interference",
            ));
        }
        // The active profile must stay above the root (form) circle of each wheel.
        let r_sap_p = (p.base_radius_m.powi(2) + s_start.powi(2)).sqrt();
        let r_sap_g = (g.base_radius_m.powi(2) + (loa - s_end).powi(2)).sqrt();
        if r_sap_p < p.root_radius_m {
            return Err(gerr(
                "pinion.root_radius_m",
                "contact starts below the pinion root circle",
            ));
        }
        if r_sap_g < g.root_radius_m {
            return Err(gerr(
                "gear.root_radius_m",
                "contact starts below the gear root circle",
            ));
        }
        let pb = 2.0 * PI * p.base_radius_m / z1;
        let eps = (s_end - s_start) / pb;
        if eps < 1.0 {
            return Err(gerr(
                "pinion.addendum_coeff",
                format!("transverse contact ratio {eps:.4} < 1: the teeth would lose contact"),
            ));
        }
        let b = p.face_width_m.min(g.face_width_m);
        let beta_b = (p.helix_angle_rad.tan() * at.cos()).atan();
        Ok(PairGeometry {
            centre_distance_m: aw,
            operating_pressure_angle_rad: alpha_w,
            loa_length_m: loa,
            s_start_m: s_start,
            s_end_m: s_end,
            s_pitch_m: p.base_radius_m * alpha_w.tan(),
            base_pitch_m: pb,
            contact_ratio: eps,
            overlap_ratio: b * beta_b.tan() / pb,
            face_width_m: b,
            base_helix_angle_rad: beta_b,
            pinion: p,
            gear: g,
        })
    }

    /// Active path length g_alpha = s_end - s_start [m].
    pub fn path_length_m(&self) -> f64 {
        self.s_end_m - self.s_start_m
    }
    /// Pinion revolutions in the basic mesh (hunting-tooth) period: z2 / gcd(z1, z2).
    pub fn basic_period_pinion_revs(&self) -> u64 {
        let (z1, z2) = (self.pinion.teeth as u64, self.gear.teeth as u64);
        z2 / gcd(z1, z2).max(1)
    }
    /// Tooth meshes in the basic period: lcm(z1, z2).
    pub fn basic_period_meshes(&self) -> u64 {
        self.basic_period_pinion_revs() * self.pinion.teeth as u64
    }
    /// Gear ratio z2 / z1.
    pub fn ratio(&self) -> f64 {
        self.gear.teeth as f64 / self.pinion.teeth as f64
    }
    /// Pinion angle of one mesh cycle, 2 pi / z1 [rad].
    pub fn mesh_angle_rad(&self) -> f64 {
        2.0 * PI / self.pinion.teeth as f64
    }
    /// Roll angle of the contact point at `s` on the pinion [rad].
    pub fn pinion_roll(&self, s: f64) -> f64 {
        s / self.pinion.base_radius_m
    }
    /// Roll angle of the contact point at `s` on the gear [rad].
    pub fn gear_roll(&self, s: f64) -> f64 {
        (self.loa_length_m - s) / self.gear.base_radius_m
    }
    /// Radius of the contact point at `s` on the given wheel [m].
    pub fn radius_at(&self, wheel: Wheel, s: f64) -> f64 {
        match wheel {
            Wheel::Pinion => (self.pinion.base_radius_m.powi(2) + s * s).sqrt(),
            Wheel::Gear => {
                (self.gear.base_radius_m.powi(2) + (self.loa_length_m - s).powi(2)).sqrt()
            }
        }
    }
    /// Radius of curvature of the involute of `wheel` at the contact point `s` [m].
    pub fn curvature_radius_at(&self, wheel: Wheel, s: f64) -> f64 {
        match wheel {
            Wheel::Pinion => s,
            Wheel::Gear => self.loa_length_m - s,
        }
    }
    /// The distance along the LOA of a point on `wheel` at radius r [m].
    pub fn s_at_radius(&self, wheel: Wheel, r: f64) -> f64 {
        match wheel {
            Wheel::Pinion => (r * r - self.pinion.base_radius_m.powi(2)).max(0.0).sqrt(),
            Wheel::Gear => {
                self.loa_length_m - (r * r - self.gear.base_radius_m.powi(2)).max(0.0).sqrt()
            }
        }
    }
    /// Position along the wheel's own active profile, 0 at its start of active profile, 1 at
    /// its tip end of contact, for the contact point at `s`.
    pub fn profile_fraction(&self, wheel: Wheel, s: f64) -> f64 {
        let g = self.path_length_m();
        match wheel {
            Wheel::Pinion => (s - self.s_start_m) / g,
            Wheel::Gear => (self.s_end_m - s) / g,
        }
    }
    /// Roll offset of the contact point of the face slice at axial position y [m] (helical
    /// contact lines; 0 for spur gears).
    pub fn slice_roll_offset_m(&self, y: f64) -> f64 {
        y * self.base_helix_angle_rad.tan()
    }
    /// Contact point along the LOA of mesh `k` on the slice at y, for pinion angle theta.
    pub fn contact_s(&self, theta: f64, k: i64, y: f64) -> f64 {
        self.s_start_m + self.pinion.base_radius_m * theta - k as f64 * self.base_pitch_m
            + self.slice_roll_offset_m(y)
    }
    /// Pinion angle from the first single-contact point (HPSTC / LPSTC) positions, as
    /// distances along the LOA: (lowest point of single tooth contact, highest point).
    pub fn single_contact_zone_m(&self) -> (f64, f64) {
        (
            self.s_end_m - self.base_pitch_m,
            self.s_start_m + self.base_pitch_m,
        )
    }
}

fn wheel(d: &GearData, name: &str) -> Result<WheelGeometry, GeometryError> {
    let f = |k: &str| format!("{name}.{k}");
    if !(5..=crate::limits::MAX_TEETH).contains(&d.teeth) {
        return Err(gerr(
            f("teeth"),
            format!(
                "{} teeth: expected 5..={} (docs/LIMITS.md)",
                d.teeth,
                crate::limits::MAX_TEETH
            ),
        ));
    }
    if !(crate::limits::MODULE_M.contains(d.module_m) && d.module_m < 1.0) {
        return Err(gerr(
            f("module_m"),
            format!(
                "{} m: must be in [1e-5, 1) m, in metres (e.g. 3.0788e-3)",
                d.module_m
            ),
        ));
    }
    if !(d.pressure_angle_deg > 5.0 && d.pressure_angle_deg < 45.0) {
        return Err(gerr(
            f("pressure_angle_deg"),
            format!("{} deg: expected 5 < alpha < 45", d.pressure_angle_deg),
        ));
    }
    if !(crate::limits::FACE_WIDTH_M.contains(d.face_width_m) && d.face_width_m < 10.0) {
        return Err(gerr(
            f("face_width_m"),
            format!("{} m: must be in [1e-5, 10) m (metres)", d.face_width_m),
        ));
    }
    if d.helix_angle_deg.is_nan() || d.helix_angle_deg.abs() >= 45.0 {
        return Err(gerr(f("helix_angle_deg"), "must be below 45 deg"));
    }
    if !(d.addendum_coeff > 0.0 && d.addendum_coeff < 3.0) {
        return Err(gerr(f("addendum_coeff"), "expected 0 < h_a/m < 3"));
    }
    if !(d.dedendum_coeff > 0.0 && d.dedendum_coeff < 3.0) {
        return Err(gerr(f("dedendum_coeff"), "expected 0 < h_f/m < 3"));
    }
    if d.profile_shift_coeff.is_nan() || d.profile_shift_coeff.abs() >= 2.0 {
        return Err(gerr(f("profile_shift_coeff"), "expected |x| < 2"));
    }
    let beta = d.helix_angle_deg.to_radians();
    let an = d.pressure_angle_deg.to_radians();
    let mt = d.module_m / beta.cos();
    let at = (an.tan() / beta.cos()).atan();
    let r = mt * d.teeth as f64 / 2.0;
    let rb = r * at.cos();
    let x = d.profile_shift_coeff;
    let ra = d
        .tip_radius_m
        .unwrap_or(r + d.module_m * (d.addendum_coeff + x));
    let rf = d
        .root_radius_m
        .unwrap_or(r - d.module_m * (d.dedendum_coeff - x));
    if !(ra.is_finite() && ra > rb) {
        return Err(gerr(
            f("tip_radius_m"),
            format!("tip radius {ra} m must exceed the base radius {rb} m"),
        ));
    }
    if !(rf.is_finite() && rf > 0.0 && rf < ra) {
        return Err(gerr(
            f("root_radius_m"),
            format!("root radius {rf} m must be in (0, tip radius)"),
        ));
    }
    let bore = d.bore_radius_m.unwrap_or(0.5 * rf);
    if !(bore > 0.0 && bore < rf) {
        return Err(gerr(
            f("bore_radius_m"),
            format!("bore radius {bore} m must be in (0, root radius {rf} m)"),
        ));
    }
    let g = WheelGeometry {
        teeth: d.teeth,
        module_m: d.module_m,
        transverse_module_m: mt,
        pitch_radius_m: r,
        base_radius_m: rb,
        tip_radius_m: ra,
        root_radius_m: rf,
        bore_radius_m: bore,
        face_width_m: d.face_width_m,
        profile_shift_coeff: x,
        addendum_coeff: d.addendum_coeff,
        dedendum_coeff: d.dedendum_coeff,
        transverse_pressure_angle_rad: at,
        normal_pressure_angle_rad: an,
        helix_angle_rad: beta,
    };
    if g.half_tooth_angle(ra) <= 0.0 {
        return Err(gerr(
            f("tip_radius_m"),
            "the tooth is pointed below the tip radius",
        ));
    }
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn thesis(z2: u32) -> PairGeometry {
        PairGeometry::new(
            &GearData::standard(32, 3.0788e-3, 0.0235),
            &GearData::standard(z2, 3.0788e-3, 0.0235),
            None,
        )
        .unwrap()
    }

    #[test]
    fn thesis_32_32_hand_values() {
        // Hand values (NOTES.md section 1): r_b = 46.290 mm, r_a = 52.340 mm, eps = 1.668,
        // p_b = 9.089 mm.
        let g = thesis(32);
        assert!((g.pinion.base_radius_m * 1e3 - 46.290).abs() < 5e-4);
        assert!((g.pinion.tip_radius_m * 1e3 - 52.340).abs() < 5e-4);
        assert!((g.contact_ratio - 1.668).abs() < 5e-4);
        assert!((g.base_pitch_m * 1e3 - 9.089).abs() < 5e-4);
        assert_eq!(g.basic_period_pinion_revs(), 1);
        // Pitch point halfway for 1:1.
        assert!((g.s_pitch_m - g.loa_length_m / 2.0).abs() < 1e-12);
    }

    #[test]
    fn inverse_involute_roundtrip() {
        for a in [0.1, 0.3, 0.35, 0.6, 1.0] {
            assert!((inverse_involute(involute(a)) - a).abs() < 1e-12);
        }
    }

    #[test]
    fn thesis_32_49_contact_ratio_and_hunting_period() {
        let g = thesis(49);
        assert!((g.contact_ratio - 1.709).abs() < 1e-3);
        assert_eq!(g.basic_period_pinion_revs(), 49);
        assert_eq!(g.basic_period_meshes(), 32 * 49);
    }

    #[test]
    fn rejects_bad_input_naming_the_field() {
        let mut p = GearData::standard(32, 3.0788e-3, 0.0235);
        p.teeth = 3;
        let e =
            PairGeometry::new(&p, &GearData::standard(32, 3.0788e-3, 0.0235), None).unwrap_err();
        assert_eq!(e.field, "pinion.teeth");
    }
}
