//! Tooth compliance sources behind one interface ([`ToothCompliance`]), used by the static TE
//! solver, and the analytic generator of `tooth-compliance/1` files.
//!
//! A source gives, for one wheel's tooth:
//! - the **body** compliance between flank load points on one line of contact (thesis C_B; the
//!   Hertzian near field excluded), and
//! - its share of the **local contact** compliance per unit face width (thesis C_c), secant and
//!   tangent, as a function of line load (linear sources return the same value for any load).
//!
//! Sources:
//! - [`ThinSlice`] (Sweeney 1994): constant pair stiffness per unit face width along the line
//!   of action, no coupling across the face, Hertz (Johnson two-cylinder approach) at the mean
//!   radius of curvature of the two profiles. The body part is the ISO 6336 c' (or the given
//!   stiffness) minus the Hertz part at the reference load, split equally between the wheels.
//! - [`Weber`]: variable stiffness along the profile from the energy method on the real tooth
//!   (bending, shear, compression; Weber 1949 / Yang & Lin 1987 / Tian 2004), the gear-body
//!   (fillet-foundation) compliance of Sainsot, Velex & Duverger (2004), and Weber's flattening
//!   to the tooth centre line; coupled across the face by an exponential influence kernel with
//!   mirror images at the free face ends plus an edge softening (see `docs/STE.md`).
//! - [`FileTooth`]: a `tooth-compliance/1` file (FE or generated), interpolated bilinearly in
//!   radius and face position, scaled by E_file / E_rig when the rig's modulus differs.
//! - [`write_analytic_file`] writes any source as a `tooth-compliance/1` file, so the analytic
//!   models and FE results share the file code path.

use super::geometry::{PairGeometry, Wheel, WheelGeometry};
use super::rig::{ComplianceModel, ContactLaw, Material, Rig};
use crate::formats::compliance::{
    ComplianceGear, ComplianceMaterial, CompliancePoint, ContactCompliance, PointGrid, Provenance,
    ToothComplianceFile,
};
use std::f64::consts::PI;
use std::sync::Arc;

/// A flank point of one tooth carrying one face slice's load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlankPoint {
    /// Radius on this wheel [m].
    pub radius_m: f64,
    /// Axial position of the slice centre, 0 .. face width [m].
    pub face_m: f64,
    /// Slice width [m].
    pub width_m: f64,
}

/// Hertz context of a contact point (shared by both teeth).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HertzCtx {
    /// Radius of curvature of this tooth's involute at the contact [m].
    pub rho_self_m: f64,
    /// Of the mating tooth [m].
    pub rho_mate_m: f64,
    /// Contact modulus E* [Pa], 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2.
    pub e_star_pa: f64,
}

impl HertzCtx {
    /// Hertz half-width a = sqrt(4 w R* / (pi E*)) [m] at line load w [N/m].
    pub fn half_width(&self, w: f64) -> f64 {
        let r = 1.0 / (1.0 / self.rho_self_m + 1.0 / self.rho_mate_m);
        (4.0 * w.max(1e-9) * r / (PI * self.e_star_pa)).sqrt()
    }
}

/// One wheel's tooth compliance.
pub trait ToothCompliance: Send + Sync {
    /// Body compliance [m/N] for loads at `pts` (one tooth): `out[i * n + j]` = displacement at
    /// point i per unit normal load at point j. `out.len() == n * n`.
    fn body_matrix(&self, pts: &[FlankPoint], out: &mut [f64]);
    /// Rim coupling to the neighbour tooth `offset` (+1: on the loaded flank's side, -1: the
    /// other): `out[i * n_load + j]` = displacement [m] of the neighbour's point `resp[i]` along
    /// its load normal per unit normal force [N] at this tooth's point `load[j]`. Returns false
    /// (and leaves `out` alone) when the source has no coupling: independent teeth.
    fn neighbour_matrix(
        &self,
        _offset: i32,
        _resp: &[FlankPoint],
        _load: &[FlankPoint],
        _out: &mut [f64],
    ) -> bool {
        false
    }
    /// Local contact compliance of this tooth per unit face width [m^2/N] at `radius_m` and line
    /// load `line_load_n_per_m`: (secant, tangent).
    fn contact(&self, radius_m: f64, line_load_n_per_m: f64, hertz: &HertzCtx) -> (f64, f64);
    /// True if [`ToothCompliance::contact`] does not depend on the load.
    fn contact_is_linear(&self) -> bool;
    /// Short description for reports.
    fn describe(&self) -> String;
    /// Face positions the source is defined at (a file's C_B face points), if any; the solver
    /// then puts its face slices there (the thesis' load points) instead of uniform slices.
    fn face_points(&self) -> Option<Vec<f64>> {
        None
    }
}

/// Tributary widths of face points on [0, b] (Voronoi cells clipped to the face).
pub fn tributary_widths(y: &[f64], b: f64) -> Vec<f64> {
    let n = y.len();
    (0..n)
        .map(|i| {
            let lo = if i == 0 { 0.0 } else { 0.5 * (y[i - 1] + y[i]) };
            let hi = if i + 1 == n {
                b
            } else {
                0.5 * (y[i] + y[i + 1])
            };
            hi - lo
        })
        .collect()
}

/// Plane-strain modulus E / (1 - nu^2).
fn e_plane(m: &Material) -> f64 {
    m.youngs_modulus_pa / (1.0 - m.poisson_ratio * m.poisson_ratio)
}

/// Contact modulus of a material pair.
pub fn e_star(a: &Material, b: &Material) -> f64 {
    1.0 / (1.0 / e_plane(a) + 1.0 / e_plane(b))
}

/// ISO 6336-1 (2006/2019, clause 9, method B) tooth stiffness values for a solid spur/helical
/// pair with the standard basic rack. Source: ISO 6336-1:2006 eqs. (95)-(99) and table 8 (q'
/// coefficients C1..C9), restated in `../shared/design/gear-domain.md` section 2.1.
pub mod iso6336 {
    /// Minimum tooth-pair flexibility q' [mm um / N] (virtual tooth numbers z_n1, z_n2).
    pub fn q_prime(zn1: f64, zn2: f64, x1: f64, x2: f64) -> f64 {
        const C: [f64; 9] = [
            0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182,
        ];
        C[0] + C[1] / zn1
            + C[2] / zn2
            + C[3] * x1
            + C[4] * x1 / zn1
            + C[5] * x2
            + C[6] * x2 / zn2
            + C[7] * x1 * x1
            + C[8] * x2 * x2
    }
    /// Single stiffness c' [N/(mm um)] = c'_th C_M C_R C_B cos(beta), solid blanks (C_R = 1),
    /// C_M = 0.8, C_B for the basic rack (h_fP / m_n, alpha_Pn [deg]).
    pub fn c_prime(q: f64, hfp_over_m: f64, alpha_pn_deg: f64, beta_rad: f64) -> f64 {
        let cb = (1.0 + 0.5 * (1.2 - hfp_over_m)) * (1.0 - 0.02 * (20.0 - alpha_pn_deg));
        (1.0 / q) * 0.8 * 1.0 * cb * beta_rad.cos()
    }
    /// Mean mesh stiffness c_gamma_alpha [N/(mm um)] = c' (0.75 eps_alpha + 0.25).
    pub fn c_gamma_alpha(c_prime: f64, eps_alpha: f64) -> f64 {
        c_prime * (0.75 * eps_alpha + 0.25)
    }
    /// ISO 6336-1's reference steel modulus E_st [Pa] (nu 0.3).
    pub const E_STEEL_PA: f64 = 206e9;
    /// Highest allowable contact stress sigma_Hlim of ISO 6336-5 (case-hardened wrought
    /// steel, quality ME) [Pa]: the top of the steel states c' was derived from.
    pub const SIGMA_HLIM_MAX_PA: f64 = 1650e6;
    /// ISO material factor for non-steel pairs: c' scales with E_mean / E_steel,
    /// E_mean = 2 E1 E2 / (E1 + E2).
    pub fn material_factor(e1: f64, e2: f64) -> f64 {
        (2.0 * e1 * e2 / (e1 + e2)) / E_STEEL_PA
    }
}

/// ISO 6336 c' of the pair [N/m per m of face width], E-scaled.
pub fn iso_c_prime_si(g: &PairGeometry, mp: &Material, mg: &Material) -> f64 {
    let beta = g.pinion.helix_angle_rad;
    let zn = |z: u32| z as f64 / beta.cos().powi(3);
    let q = iso6336::q_prime(
        zn(g.pinion.teeth),
        zn(g.gear.teeth),
        g.pinion.profile_shift_coeff,
        g.gear.profile_shift_coeff,
    );
    let c = iso6336::c_prime(
        q,
        g.pinion.dedendum_coeff,
        g.pinion.normal_pressure_angle_rad.to_degrees(),
        beta,
    );
    // N/(mm um) = 1e9 N/m^2 (per metre of face and metre of deflection).
    c * 1e9 * iso6336::material_factor(mp.youngs_modulus_pa, mg.youngs_modulus_pa)
}

/// ISO 6336 mean mesh stiffness c_gamma_alpha x b [N/m] of the pair, at ISO's reference load
/// (the low-load factor ((F_t K_A / b) / 100)^0.25 below 100 N/mm, ISO's allowance for
/// deviations, is not applied: the STE models the flank deviations themselves).
pub fn iso_mesh_stiffness(g: &PairGeometry, mp: &Material, mg: &Material) -> f64 {
    iso6336::c_gamma_alpha(iso_c_prime_si(g, mp, mg), g.contact_ratio) * g.face_width_m
}

/// Johnson two-cylinder approach per body: w (1 - nu^2) / (pi E) (2 ln(4 rho / a) - 1)
/// [m] (Johnson, Contact Mechanics, 1985, eq. 5.33 form); per unit line load it is the secant
/// compliance [m^2/N].
fn johnson_per_body(w: f64, m: &Material, rho: f64, a: f64) -> f64 {
    let k = (1.0 - m.poisson_ratio.powi(2)) / (PI * m.youngs_modulus_pa);
    w * k * (2.0 * (4.0 * rho / a).ln() - 1.0).max(0.05)
}

/// Weber's flattening of one tooth to its centre line, plane strain:
/// 2 w (1 - nu^2) / (pi E) [ln(2 h / a) - nu / (2 (1 - nu))] [m] (Weber 1949;
/// gear-domain.md section 2.3(c)).
fn weber_flattening(w: f64, m: &Material, h: f64, a: f64) -> f64 {
    let nu = m.poisson_ratio;
    let k = 2.0 * (1.0 - nu * nu) / (PI * m.youngs_modulus_pa);
    w * k * ((2.0 * h / a).ln() - nu / (2.0 * (1.0 - nu))).max(0.05)
}

/// Sweeney's thin-slice tooth (one wheel's half of the pair).
pub struct ThinSlice {
    /// Body compliance of this wheel per unit face width [m^2/N].
    pub body_per_width: f64,
    pub material: Material,
    /// Mean radius of curvature used for Hertz [m].
    pub rho_mean_m: f64,
    /// Fixed: line load at which the contact compliance is evaluated [N/m]; None = nonlinear.
    pub fixed_line_load: Option<f64>,
    /// Contact modulus of the pair [Pa].
    pub e_star_pa: f64,
}

impl ThinSlice {
    fn hertz(&self, w: f64) -> f64 {
        let ctx = HertzCtx {
            rho_self_m: self.rho_mean_m,
            rho_mate_m: self.rho_mean_m,
            e_star_pa: self.e_star_pa,
        };
        johnson_per_body(w, &self.material, self.rho_mean_m, ctx.half_width(w)) / w
    }
}

impl ToothCompliance for ThinSlice {
    fn body_matrix(&self, pts: &[FlankPoint], out: &mut [f64]) {
        let n = pts.len();
        out.iter_mut().for_each(|v| *v = 0.0);
        for (i, p) in pts.iter().enumerate() {
            out[i * n + i] = self.body_per_width / p.width_m;
        }
    }
    fn contact(&self, _r: f64, w: f64, _h: &HertzCtx) -> (f64, f64) {
        let w = self.fixed_line_load.unwrap_or(w).max(1.0);
        let c = self.hertz(w);
        if self.fixed_line_load.is_some() {
            return (c, c);
        }
        // d/dw [w k (2 ln(4 rho/a) - 1)] with a ~ sqrt(w): secant - k.
        let k =
            (1.0 - self.material.poisson_ratio.powi(2)) / (PI * self.material.youngs_modulus_pa);
        (c, (c - k).max(0.05 * c))
    }
    fn contact_is_linear(&self) -> bool {
        self.fixed_line_load.is_some()
    }
    fn describe(&self) -> String {
        format!(
            "thin slice (Sweeney): body {:.4e} m^2/N per wheel, Hertz at mean radius {:.3} mm",
            self.body_per_width,
            self.rho_mean_m * 1e3
        )
    }
}

/// Weber-type variable-stiffness tooth with face coupling.
pub struct Weber {
    pub wheel: WheelGeometry,
    pub material: Material,
    /// Radii of the table [m], increasing.
    radii: Vec<f64>,
    /// Body compliance per unit face width at each radius [m^2/N] (bending + shear +
    /// compression + foundation).
    q_body: Vec<f64>,
    /// Distance from the contact point to the tooth centre line along the load line [m].
    h_centre: Vec<f64>,
    pub coupling_length_m: f64,
    pub local_fraction: f64,
    pub edge_softening: f64,
    pub face_width_m: f64,
    pub fixed_line_load: Option<f64>,
    /// Radius of curvature of the mating tooth as a function of this tooth's radius is needed
    /// for the fixed evaluation; given per call through [`HertzCtx`].
    _private: (),
}

/// Components of the single-tooth compliance per unit width at one radius [m^2/N].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToothParts {
    pub bending: f64,
    pub shear: f64,
    pub compression: f64,
    pub foundation: f64,
    /// Load angle alpha_1 [rad] (force vs. the normal to the tooth centre line).
    pub load_angle_rad: f64,
    /// Contact point to tooth centre line along the load line [m].
    pub h_centre_m: f64,
}

impl ToothParts {
    pub fn total(&self) -> f64 {
        self.bending + self.shear + self.compression + self.foundation
    }
}

/// Half thickness of the tooth at radius rho: the involute above the base circle, a radial line
/// below it down to the root circle (the usual energy-method simplification, Tian 2004).
fn half_thickness(w: &WheelGeometry, rho: f64) -> (f64, f64) {
    let psi = w.half_tooth_angle(rho.max(w.base_radius_m));
    (rho * psi.sin(), rho * psi.cos())
}

/// Energy-method single-tooth compliance per unit face width for a normal load at radius
/// `rc` (Yang & Lin 1987; Tian 2004; plane strain), plus the Sainsot et al. (2004) fillet
/// foundation term (coefficients from gear-domain.md section 2.3(b)).
pub fn tooth_parts(w: &WheelGeometry, m: &Material, rc: f64) -> ToothParts {
    let ep = e_plane(m);
    let g = m.youngs_modulus_pa / (2.0 * (1.0 + m.poisson_ratio));
    let rc = rc.clamp(w.base_radius_m * (1.0 + 1e-9), w.tip_radius_m);
    let ac = (w.base_radius_m / rc).acos();
    let psi_c = w.half_tooth_angle(rc);
    let a1 = ac - psi_c;
    let (hc, yc) = (rc * psi_c.sin(), rc * psi_c.cos());
    let rf = w.root_radius_m;
    // Integrate along the centre line from the root circle to the load height.
    let nstep = 400;
    let (mut kb, mut ks, mut ka) = (0.0, 0.0, 0.0);
    let (ca, sa) = (a1.cos(), a1.sin());
    // Parametrise by radius rho in [rf, rc]; section at centre-line height y(rho).
    let mut prev: Option<(f64, f64)> = None;
    for i in 0..=nstep {
        let rho = rf + (rc - rf) * i as f64 / nstep as f64;
        let (h, y) = half_thickness(w, rho);
        if let Some((h0, y0)) = prev {
            let hm = 0.5 * (h + h0);
            let ym = 0.5 * (y + y0);
            let dy = y - y0;
            let area = 2.0 * hm;
            let inertia = (2.0 * hm).powi(3) / 12.0;
            let arm = (yc - ym) * ca - hc * sa;
            kb += arm * arm / (ep * inertia) * dy;
            ks += 1.2 * ca * ca / (g * area) * dy;
            ka += sa * sa / (ep * area) * dy;
        }
        prev = Some((h, y));
    }
    // Sainsot fillet foundation.
    let theta_f = w.half_tooth_angle(w.base_radius_m);
    let s_f = 2.0 * rf * theta_f;
    let ym = yc - hc * a1.tan();
    let u_f = ym - rf;
    let hf = rf / w.bore_radius_m;
    let coef = |a: f64, b: f64, c: f64, d: f64, e: f64, f: f64| {
        a / (theta_f * theta_f) + b * hf * hf + c * hf / theta_f + d / theta_f + e * hf + f
    };
    let l = coef(-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045);
    let mm = coef(60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086);
    let p = coef(-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236);
    let q = coef(
        -6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904,
    );
    let x = u_f / s_f;
    let found = ca * ca / ep * (l * x * x + mm * x + p * (1.0 + q * a1.tan().powi(2)));
    ToothParts {
        bending: kb,
        shear: ks,
        compression: ka,
        foundation: found.max(0.0),
        load_angle_rad: a1,
        h_centre_m: hc / ca,
    }
}

/// Weber model options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeberOptions {
    pub coupling_length_m: f64,
    pub local_fraction: f64,
    pub edge_softening: f64,
    pub fixed_line_load: Option<f64>,
}

impl Weber {
    pub fn new(wheel: &WheelGeometry, material: &Material, o: WeberOptions) -> Self {
        let n = 96;
        let r0 = wheel.base_radius_m * 1.0005;
        let r1 = wheel.tip_radius_m;
        let mut radii = Vec::with_capacity(n);
        let mut q = Vec::with_capacity(n);
        let mut h = Vec::with_capacity(n);
        for i in 0..n {
            let r = r0 + (r1 - r0) * i as f64 / (n - 1) as f64;
            let t = tooth_parts(wheel, material, r);
            radii.push(r);
            q.push(t.total());
            h.push(t.h_centre_m);
        }
        Weber {
            wheel: wheel.clone(),
            material: material.clone(),
            radii,
            q_body: q,
            h_centre: h,
            coupling_length_m: o.coupling_length_m,
            local_fraction: o.local_fraction,
            edge_softening: o.edge_softening,
            face_width_m: wheel.face_width_m,
            fixed_line_load: o.fixed_line_load,
            _private: (),
        }
    }

    fn interp(&self, table: &[f64], r: f64) -> f64 {
        let rs = &self.radii;
        let n = rs.len();
        if r <= rs[0] {
            return table[0];
        }
        if r >= rs[n - 1] {
            return table[n - 1];
        }
        let t = (r - rs[0]) / (rs[n - 1] - rs[0]) * (n - 1) as f64;
        let i = (t.floor() as usize).min(n - 2);
        let f = t - i as f64;
        table[i] * (1.0 - f) + table[i + 1] * f
    }

    /// Body compliance per unit face width at radius r [m^2/N].
    pub fn q_at(&self, r: f64) -> f64 {
        self.interp(&self.q_body, r)
    }

    /// Edge softening factor at face position y.
    fn edge(&self, y: f64) -> f64 {
        let d = y.min(self.face_width_m - y).max(0.0);
        1.0 + self.edge_softening * (-d / self.coupling_length_m).exp()
    }
}

/// (1 / (dy_i dy_j)) * integral over slice i x slice j of g(y, eta), with
/// g = (1/(2 L)) [exp(-|y - eta| / L) + exp(-(y + eta) / L) + exp(-(2 b - y - eta) / L)]
/// (exponential kernel with mirror images at the free face ends, integral 1 across the face).
fn kernel_avg(a0: f64, a1: f64, b0: f64, b1: f64, l: f64, b: f64) -> f64 {
    let tol = 1e-9 * b;
    let same = (a0 - b0).abs() < tol && (a1 - b1).abs() < tol;
    let direct = if same {
        let h = a1 - a0;
        2.0 * l * (h - l * (1.0 - (-h / l).exp()))
    } else {
        // Disjoint intervals: integral of exp(-|y - eta|/L) = L^2 (e^-(c-b)... ) in closed form.
        // Order by midpoint (adjacent slices may overlap by round-off); the gap between
        // them is clamped at zero.
        let (p0, p1, q0, q1) = if a0 + a1 <= b0 + b1 {
            (a0, a1, b0.max(a1), b1)
        } else {
            (b0, b1, a0.max(b1), a1)
        };
        let e = |x: f64| (-x / l).exp();
        l * l * (e(q0 - p1) - e(q1 - p1) - e(q0 - p0) + e(q1 - p0))
    };
    let e = |x: f64| (-x / l).exp();
    let img0 = l * l * (e(a0) - e(a1)) * (e(b0) - e(b1));
    let img1 = l * l * (e(b - a1) - e(b - a0)) * (e(b - b1) - e(b - b0));
    (direct + img0 + img1) / (2.0 * l * (a1 - a0) * (b1 - b0))
}

impl ToothCompliance for Weber {
    fn body_matrix(&self, pts: &[FlankPoint], out: &mut [f64]) {
        let n = pts.len();
        let b = self.face_width_m;
        let l = self.coupling_length_m;
        let alpha = self.local_fraction;
        let q: Vec<f64> = pts
            .iter()
            .map(|p| self.q_at(p.radius_m) * self.edge(p.face_m))
            .collect();
        for i in 0..n {
            let (pi_, a0, a1) = (
                pts[i],
                pts[i].face_m - 0.5 * pts[i].width_m,
                pts[i].face_m + 0.5 * pts[i].width_m,
            );
            for j in 0..n {
                let pj = pts[j];
                let (b0, b1) = (pj.face_m - 0.5 * pj.width_m, pj.face_m + 0.5 * pj.width_m);
                // The local part couples points of the same face slice (at any radius: the
                // same thin slice), not neighbouring slices.
                let same_slice = (pi_.face_m - pj.face_m).abs() < 1e-12
                    && (pi_.width_m - pj.width_m).abs() < 1e-12;
                let k = (1.0 - alpha)
                    * kernel_avg(a0.max(0.0), a1.min(b), b0.max(0.0), b1.min(b), l, b)
                    + if same_slice { alpha / pi_.width_m } else { 0.0 };
                out[i * n + j] = (q[i] * q[j]).sqrt() * k;
            }
        }
    }
    fn contact(&self, r: f64, w: f64, hz: &HertzCtx) -> (f64, f64) {
        let w = self.fixed_line_load.unwrap_or(w).max(1.0);
        let h = self.interp(&self.h_centre, r);
        let a = hz.half_width(w);
        let c = weber_flattening(w, &self.material, h, a) / w;
        if self.fixed_line_load.is_some() {
            return (c, c);
        }
        let k = 2.0 * (1.0 - self.material.poisson_ratio.powi(2))
            / (PI * self.material.youngs_modulus_pa);
        (c, (c - 0.5 * k).max(0.05 * c))
    }
    fn contact_is_linear(&self) -> bool {
        self.fixed_line_load.is_some()
    }
    fn describe(&self) -> String {
        format!(
            "Weber-type (energy method + Sainsot foundation + Weber flattening), face coupling {:.2} mm, local {:.2}, edge +{:.0} %",
            self.coupling_length_m * 1e3,
            self.local_fraction,
            self.edge_softening * 100.0
        )
    }
}

/// A `tooth-compliance/1` file as a compliance source.
pub struct FileTooth {
    pub file: ToothComplianceFile,
    grid: PointGrid,
    /// Symmetric part of C_B, row-major.
    c: Vec<f64>,
    /// Neighbour coupling matrices (offset +1 / -1), row-major, as in the file.
    cross: Vec<(i32, Vec<f64>)>,
    /// Compliance multiplier E_file / E_rig.
    pub scale: f64,
    pub linear: bool,
    /// Base radius of the file's gear [m] (roll angles of the contact table).
    rb: f64,
    /// Contact table radii, increasing [m].
    contact_r: Vec<f64>,
}

impl FileTooth {
    /// From a parsed file, for a rig wheel of modulus `rig_e_pa`; `nonlinear` uses the
    /// deflection table when present.
    pub fn new(file: ToothComplianceFile, rig_e_pa: f64, nonlinear: bool) -> Result<Self, String> {
        let grid = file.grid()?;
        let n = file.points.len();
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                c[i * n + j] =
                    0.5 * (file.body_compliance_m_per_n[i][j] + file.body_compliance_m_per_n[j][i]);
            }
        }
        let cross = file
            .neighbour_body_compliance_m_per_n
            .iter()
            .flatten()
            .filter_map(|(k, m)| {
                let off = match k.as_str() {
                    "+1" => 1,
                    "-1" => -1,
                    _ => return None,
                };
                Some((off, m.iter().flatten().copied().collect()))
            })
            .collect();
        let g = &file.gear;
        let rb = g.module_m * g.teeth as f64 / 2.0 * g.pressure_angle_deg.to_radians().cos();
        let contact_r = file
            .contact
            .roll_angle_deg
            .iter()
            .map(|d| rb * (1.0 + d.to_radians().powi(2)).sqrt())
            .collect();
        let linear = !(nonlinear && file.contact.deflection_m.is_some());
        Ok(FileTooth {
            scale: file.material.youngs_modulus_pa / rig_e_pa,
            file,
            grid,
            c,
            cross,
            linear,
            rb,
            contact_r,
        })
    }

    /// Interpolation weights of a flank point on the grid: up to 4 (row, weight).
    fn weights(&self, r: f64, y: f64) -> [(usize, f64); 4] {
        let (ia, fa) = bracket(&self.grid.radii_m, r);
        let (iy, fy) = bracket(&self.grid.face_m, y);
        let ia1 = (ia + 1).min(self.grid.radii_m.len() - 1);
        let iy1 = (iy + 1).min(self.grid.face_m.len() - 1);
        let idx = &self.grid.index;
        [
            (idx[ia][iy], (1.0 - fa) * (1.0 - fy)),
            (idx[ia1][iy], fa * (1.0 - fy)),
            (idx[ia][iy1], (1.0 - fa) * fy),
            (idx[ia1][iy1], fa * fy),
        ]
    }

    /// Base radius implied by the file's gear data [m].
    pub fn base_radius_m(&self) -> f64 {
        self.rb
    }
}

/// Index i and fraction f with x in [v[i], v[i+1]] (clamped at the ends).
fn bracket(v: &[f64], x: f64) -> (usize, f64) {
    let n = v.len();
    if n == 1 || x <= v[0] {
        return (0, 0.0);
    }
    if x >= v[n - 1] {
        return (n - 1, 0.0);
    }
    let i = v.partition_point(|&t| t <= x).saturating_sub(1).min(n - 2);
    (i, (x - v[i]) / (v[i + 1] - v[i]))
}

fn interp1(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let (i, f) = bracket(xs, x);
    if f == 0.0 || i + 1 >= ys.len() {
        ys[i]
    } else {
        ys[i] * (1.0 - f) + ys[i + 1] * f
    }
}

impl ToothCompliance for FileTooth {
    fn body_matrix(&self, pts: &[FlankPoint], out: &mut [f64]) {
        let n = pts.len();
        let nf = self.file.points.len();
        let w: Vec<[(usize, f64); 4]> = pts
            .iter()
            .map(|p| self.weights(p.radius_m, p.face_m))
            .collect();
        for i in 0..n {
            for j in 0..n {
                let mut s = 0.0;
                for &(a, wa) in &w[i] {
                    if wa == 0.0 {
                        continue;
                    }
                    for &(b, wb) in &w[j] {
                        if wb != 0.0 {
                            s += wa * wb * self.c[a * nf + b];
                        }
                    }
                }
                out[i * n + j] = s * self.scale;
            }
        }
    }
    fn neighbour_matrix(
        &self,
        offset: i32,
        resp: &[FlankPoint],
        load: &[FlankPoint],
        out: &mut [f64],
    ) -> bool {
        let Some((_, c)) = self.cross.iter().find(|(o, _)| *o == offset) else {
            return false;
        };
        let n = self.file.points.len();
        let wr: Vec<_> = resp
            .iter()
            .map(|p| self.weights(p.radius_m, p.face_m))
            .collect();
        let wl: Vec<_> = load
            .iter()
            .map(|p| self.weights(p.radius_m, p.face_m))
            .collect();
        for (i, ri) in wr.iter().enumerate() {
            for (j, lj) in wl.iter().enumerate() {
                let mut s = 0.0;
                for &(a, wa) in ri {
                    for &(b, wb) in lj {
                        s += wa * wb * c[a * n + b];
                    }
                }
                out[i * load.len() + j] = s * self.scale;
            }
        }
        true
    }
    fn contact(&self, r: f64, w: f64, _h: &HertzCtx) -> (f64, f64) {
        let k = &self.file.contact;
        if self.linear {
            let c = interp1(&self.contact_r, &k.compliance_m_per_n, r) * self.scale;
            return (c, c);
        }
        let (Some(loads), Some(defl)) = (&k.line_loads_n_per_m, &k.deflection_m) else {
            let c = interp1(&self.contact_r, &k.compliance_m_per_n, r) * self.scale;
            return (c, c);
        };
        // Deflection vs load at this radius: interpolate the rows in radius, then in load.
        let (i, f) = bracket(&self.contact_r, r);
        let i1 = (i + 1).min(defl.len() - 1);
        let row: Vec<f64> = (0..loads.len())
            .map(|j| defl[i][j] * (1.0 - f) + defl[i1][j] * f)
            .collect();
        let w = w.max(loads[0] * 1e-3);
        let d = if w <= loads[0] {
            row[0] * w / loads[0]
        } else {
            interp1(loads, &row, w)
        };
        let (j, _) = bracket(loads, w);
        let j1 = (j + 1).min(loads.len() - 1);
        let tangent = if j1 > j {
            (row[j1] - row[j]) / (loads[j1] - loads[j])
        } else {
            d / w
        };
        (d / w * self.scale, tangent.max(1e-3 * d / w) * self.scale)
    }
    fn contact_is_linear(&self) -> bool {
        self.linear
    }
    fn face_points(&self) -> Option<Vec<f64>> {
        Some(self.grid.face_m.clone())
    }
    fn describe(&self) -> String {
        format!(
            "tooth-compliance/1 ({} points, contact {}, E scale {:.4})",
            self.file.points.len(),
            self.file.contact.method,
            self.scale
        )
    }
}

/// Both wheels' compliance sources and the pair's contact modulus.
#[derive(Clone)]
pub struct PairCompliance {
    pub pinion: Arc<dyn ToothCompliance>,
    pub gear: Arc<dyn ToothCompliance>,
    pub e_star_pa: f64,
    pub model: ComplianceModel,
    pub warnings: Vec<String>,
}

impl PairCompliance {
    pub fn linear(&self) -> bool {
        self.pinion.contact_is_linear() && self.gear.contact_is_linear()
    }
    /// Hertz context of the point at `s` for `wheel`.
    pub fn hertz(&self, g: &PairGeometry, wheel: Wheel, s: f64) -> HertzCtx {
        let (a, b) = match wheel {
            Wheel::Pinion => (Wheel::Pinion, Wheel::Gear),
            Wheel::Gear => (Wheel::Gear, Wheel::Pinion),
        };
        HertzCtx {
            rho_self_m: g.curvature_radius_at(a, s).max(1e-6),
            rho_mate_m: g.curvature_radius_at(b, s).max(1e-6),
            e_star_pa: self.e_star_pa,
        }
    }
    pub fn describe(&self) -> String {
        format!(
            "pinion: {}; gear: {}",
            self.pinion.describe(),
            self.gear.describe()
        )
    }
    /// Face slices (centres, widths) [m]: the pinion source's face points if it has them
    /// (file), else `n` uniform slices.
    pub fn face_layout(&self, b: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        match self
            .pinion
            .face_points()
            .or_else(|| self.gear.face_points())
        {
            Some(y) => {
                let w = tributary_widths(&y, b);
                (y, w)
            }
            None => {
                let dy = b / n as f64;
                ((0..n).map(|f| (f as f64 + 0.5) * dy).collect(), vec![dy; n])
            }
        }
    }
}

/// Build the compliance sources a rig selects. `reference_torque_nm` overrides the rig's
/// reference torque for `fixed` analytic contact (None: the rig's, else its operating torque).
pub fn from_rig(rig: &Rig, reference_torque_nm: Option<f64>) -> Result<PairCompliance, String> {
    let g = &rig.geometry;
    let spec = &rig.file.compliance;
    let (mp, mg) = (&rig.pinion_material, &rig.gear_material);
    let es = e_star(mp, mg);
    let t_ref = reference_torque_nm
        .or(spec.reference_torque_nm)
        .unwrap_or(rig.torque_nm());
    let w_ref = t_ref / g.pinion.base_radius_m / g.face_width_m;
    let fixed = match spec.contact {
        ContactLaw::Fixed => Some(w_ref),
        ContactLaw::Nonlinear => None,
    };
    let mut warnings = Vec::new();
    let (pinion, gear): (Arc<dyn ToothCompliance>, Arc<dyn ToothCompliance>) = match spec.model {
        ComplianceModel::ThinSlice => {
            let c_pair = spec
                .thin_slice_stiffness_n_per_m2
                .unwrap_or_else(|| iso_c_prime_si(g, mp, mg));
            let rho = 0.5
                * (g.curvature_radius_at(Wheel::Pinion, g.s_pitch_m)
                    + g.curvature_radius_at(Wheel::Gear, g.s_pitch_m));
            let mk = |m: &Material| ThinSlice {
                body_per_width: 0.0,
                material: m.clone(),
                rho_mean_m: rho,
                fixed_line_load: fixed,
                e_star_pa: es,
            };
            let (mut tp, mut tg) = (mk(mp), mk(mg));
            let hz = HertzCtx {
                rho_self_m: rho,
                rho_mate_m: rho,
                e_star_pa: es,
            };
            let hertz = tp.contact(0.0, w_ref, &hz).0 + tg.contact(0.0, w_ref, &hz).0;
            let body = 1.0 / c_pair - hertz;
            if body <= 0.0 {
                return Err(format!(
                    "thin slice: the pair stiffness {c_pair:.4e} N/m^2 is stiffer than its Hertz part alone"
                ));
            }
            // Split the body compliance in proportion to 1/E'.
            let (ep, eg) = (e_plane(mp), e_plane(mg));
            tp.body_per_width = body * (1.0 / ep) / (1.0 / ep + 1.0 / eg);
            tg.body_per_width = body * (1.0 / eg) / (1.0 / ep + 1.0 / eg);
            (Arc::new(tp), Arc::new(tg))
        }
        ComplianceModel::Weber => {
            let o = WeberOptions {
                coupling_length_m: spec
                    .face_coupling_length_m
                    .unwrap_or(2.25 * g.pinion.module_m),
                local_fraction: spec.face_local_fraction.unwrap_or(0.4),
                edge_softening: spec.edge_softening.unwrap_or(0.15),
                fixed_line_load: fixed,
            };
            (
                Arc::new(Weber::new(&g.pinion, mp, o)),
                Arc::new(Weber::new(&g.gear, mg, o)),
            )
        }
        ComplianceModel::File => {
            let nonlinear = spec.contact == ContactLaw::Nonlinear;
            let load = |p: &std::path::Path,
                        w: &WheelGeometry,
                        m: &Material,
                        name: &str,
                        warnings: &mut Vec<String>|
             -> Result<FileTooth, String> {
                let path = rig.resolve(p);
                let (f, w_) = ToothComplianceFile::read(&path).map_err(|e| e.to_string())?;
                warnings.extend(w_);
                check_file_gear(&f, w, name).map_err(|e| format!("{}: {e}", path.display()))?;
                if (f.material.youngs_modulus_pa - m.youngs_modulus_pa).abs()
                    > 1e-6 * m.youngs_modulus_pa
                {
                    warnings.push(format!(
                        "{}: computed with E = {:.4e} Pa, the rig's {name} has {:.4e} Pa: compliance scaled by {:.4}",
                        path.display(),
                        f.material.youngs_modulus_pa,
                        m.youngs_modulus_pa,
                        f.material.youngs_modulus_pa / m.youngs_modulus_pa
                    ));
                }
                FileTooth::new(f, m.youngs_modulus_pa, nonlinear)
                    .map_err(|e| format!("{}: {e}", path.display()))
            };
            let pf = spec
                .pinion_file
                .as_ref()
                .ok_or("compliance.pinion_file is required for model = \"file\"")?;
            let gf = spec.gear_file.as_ref().unwrap_or(pf);
            (
                Arc::new(load(pf, &g.pinion, mp, "pinion", &mut warnings)?),
                Arc::new(load(gf, &g.gear, mg, "gear", &mut warnings)?),
            )
        }
    };
    Ok(PairCompliance {
        pinion,
        gear,
        e_star_pa: es,
        model: spec.model,
        warnings,
    })
}

fn check_file_gear(f: &ToothComplianceFile, w: &WheelGeometry, name: &str) -> Result<(), String> {
    let g = &f.gear;
    let rel = |a: f64, b: f64| (a - b).abs() > 1e-6 * b.abs().max(1e-12);
    if g.teeth != w.teeth
        || rel(g.module_m, w.module_m)
        || rel(g.face_width_m, w.face_width_m)
        || rel(
            g.pressure_angle_deg,
            w.normal_pressure_angle_rad.to_degrees(),
        )
        || (g.profile_shift_coeff - w.profile_shift_coeff).abs() > 1e-9
    {
        return Err(format!(
            "gear data (z = {}, m = {} m, b = {} m, alpha = {} deg, x = {}) do not match the rig's {name}",
            g.teeth, g.module_m, g.face_width_m, g.pressure_angle_deg, g.profile_shift_coeff
        ));
    }
    Ok(())
}

/// The `gear` block of a `tooth-compliance/1` file (both compliance sources).
pub(crate) fn file_gear(w: &WheelGeometry) -> ComplianceGear {
    ComplianceGear {
        teeth: w.teeth,
        module_m: w.module_m,
        pressure_angle_deg: w.normal_pressure_angle_rad.to_degrees(),
        face_width_m: w.face_width_m,
        addendum_coeff: w.addendum_coeff,
        dedendum_coeff: w.dedendum_coeff,
        profile_shift_coeff: w.profile_shift_coeff,
    }
}

/// The `material` block of a `tooth-compliance/1` file.
pub(crate) fn file_material(m: &Material) -> ComplianceMaterial {
    ComplianceMaterial {
        youngs_modulus_pa: m.youngs_modulus_pa,
        poisson_ratio: m.poisson_ratio,
    }
}

/// Write a wheel's compliance source as a `tooth-compliance/1` file sampled on
/// `n_profile` radii across the active profile x `n_face` face positions (0 .. b), with the
/// contact compliance at the reference line load and, for nonlinear sources, a deflection
/// table over `line_loads`.
#[allow(clippy::too_many_arguments)]
pub fn analytic_file(
    src: &dyn ToothCompliance,
    pair: &PairCompliance,
    g: &PairGeometry,
    wheel: Wheel,
    material: &Material,
    n_profile: usize,
    n_face: usize,
    line_load_n_per_m: f64,
    method: &str,
) -> ToothComplianceFile {
    let w = match wheel {
        Wheel::Pinion => &g.pinion,
        Wheel::Gear => &g.gear,
    };
    let (s0, s1) = (g.s_start_m, g.s_end_m);
    let mut radii: Vec<f64> = (0..n_profile)
        .map(|i| {
            let s = s0 + (s1 - s0) * i as f64 / (n_profile.max(2) - 1) as f64;
            g.radius_at(wheel, s)
        })
        .collect();
    radii.sort_by(f64::total_cmp);
    let b = w.face_width_m;
    // Face points at the centres of n_face equal strips: a point carries its strip's load,
    // so the file reproduces the source for a solver using the file's face points.
    let face: Vec<f64> = (0..n_face)
        .map(|i| b * (i as f64 + 0.5) / n_face.max(1) as f64)
        .collect();
    let widths = tributary_widths(&face, b);
    let rb = w.base_radius_m;
    let roll_deg = |r: f64| ((r * r - rb * rb).max(0.0).sqrt() / rb).to_degrees();
    let mut points = Vec::new();
    for &r in &radii {
        for &y in &face {
            points.push(CompliancePoint {
                id: points.len() as u32 + 1,
                roll_angle_deg: roll_deg(r),
                radius_m: r,
                face_position_m: y,
            });
        }
    }
    let fp: Vec<FlankPoint> = points
        .iter()
        .enumerate()
        .map(|(i, p)| FlankPoint {
            radius_m: p.radius_m,
            face_m: p.face_position_m,
            width_m: widths[i % n_face.max(1)],
        })
        .collect();
    let n = fp.len();
    let mut c = vec![0.0; n * n];
    src.body_matrix(&fp, &mut c);
    let body: Vec<Vec<f64>> = (0..n).map(|i| c[i * n..(i + 1) * n].to_vec()).collect();
    let contact_r: Vec<f64> = radii.clone();
    let hz = |r: f64| {
        let s = g.s_at_radius(wheel, r);
        pair.hertz(g, wheel, s)
    };
    let compliance: Vec<f64> = contact_r
        .iter()
        .map(|&r| src.contact(r, line_load_n_per_m, &hz(r)).0)
        .collect();
    let (line_loads, defl) = if src.contact_is_linear() {
        (None, None)
    } else {
        let loads: Vec<f64> = (0..12)
            .map(|k| line_load_n_per_m * 0.05 * 1.5f64.powi(k))
            .collect();
        let d: Vec<Vec<f64>> = contact_r
            .iter()
            .map(|&r| {
                loads
                    .iter()
                    .map(|&wl| src.contact(r, wl, &hz(r)).0 * wl)
                    .collect()
            })
            .collect();
        (Some(loads), Some(d))
    };
    ToothComplianceFile {
        format: crate::formats::compliance::FORMAT.into(),
        gear: file_gear(w),
        material: file_material(material),
        points,
        body_compliance_m_per_n: body,
        neighbour_body_compliance_m_per_n: None,
        contact: ContactCompliance {
            roll_angle_deg: contact_r.iter().map(|&r| roll_deg(r)).collect(),
            line_load_n_per_m,
            compliance_m_per_n: compliance,
            method: method.to_string(),
            line_loads_n_per_m: line_loads,
            deflection_m: defl,
        },
        provenance: Provenance {
            engine: "gearfe".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            deck: String::new(),
            mesh: format!("analytic: {}", src.describe()),
            elements: 0,
            dofs: 0,
            created_utc: utc_now(),
            contact_deck: None,
            contact_elements: None,
            contact_solves: None,
        },
    }
}

/// Current UTC time as `YYYY-MM-DDTHH:MM:SSZ` (civil-from-days, no dependency).
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let days = secs.div_euclid(86400);
    let rem = secs.rem_euclid(86400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if m <= 2 { y + 1 } else { y };
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    )
}

/// Write the analytic files of both wheels of a rig (the generator). Returns the paths.
pub fn write_analytic_files(
    rig: &Rig,
    dir: &std::path::Path,
    n_profile: usize,
    n_face: usize,
) -> Result<Vec<std::path::PathBuf>, String> {
    let pair = from_rig(rig, None)?;
    let g = &rig.geometry;
    let t_ref = rig
        .file
        .compliance
        .reference_torque_nm
        .unwrap_or(rig.torque_nm());
    let w_ref = t_ref / g.pinion.base_radius_m / g.face_width_m;
    let method = match pair.model {
        ComplianceModel::ThinSlice => "hertz-johnson-mean-radius",
        ComplianceModel::Weber => "hertz-weber",
        ComplianceModel::File => "file",
    };
    let mut out = Vec::new();
    for (wheel, src, m) in [
        (Wheel::Pinion, &pair.pinion, &rig.pinion_material),
        (Wheel::Gear, &pair.gear, &rig.gear_material),
    ] {
        let f = analytic_file(
            src.as_ref(),
            &pair,
            g,
            wheel,
            m,
            n_profile,
            n_face,
            w_ref,
            method,
        );
        let p = dir.join(format!(
            "{}-{}-compliance.json",
            if rig.file.name.is_empty() {
                "rig"
            } else {
                &rig.file.name
            },
            wheel.as_str()
        ));
        f.write(&p).map_err(|e| e.to_string())?;
        out.push(p);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gear::geometry::GearData;

    fn steel_pair() -> PairGeometry {
        PairGeometry::new(
            &GearData::standard(32, 3.0788e-3, 0.0235),
            &GearData::standard(32, 3.0788e-3, 0.0235),
            None,
        )
        .unwrap()
    }

    #[test]
    fn iso6336_worked_values_of_gear_domain_table() {
        // gear-domain.md section 2.1 worked table: 50/50, m = 3, b = 20: q' = 0.05550,
        // c' = 14.05, eps = 1.755, c_gamma = 22.01 N/(mm um).
        let q = iso6336::q_prime(50.0, 50.0, 0.0, 0.0);
        assert!((q - 0.05550).abs() < 5e-5);
        let c = iso6336::c_prime(q, 1.25, 20.0, 0.0);
        assert!((c - 14.05).abs() < 0.01);
        assert!((iso6336::c_gamma_alpha(c, 1.755) - 22.01).abs() < 0.02);
    }

    #[test]
    fn kernel_integrates_to_one_across_a_wide_face() {
        // Mirror images make a uniform line load give a uniform deflection: sum_j K_ij dy_j ~ 1.
        let b = 0.1;
        let l = 0.005;
        let n = 20;
        let dy = b / n as f64;
        for i in [0, 5, 19] {
            let s: f64 = (0..n)
                .map(|j| {
                    kernel_avg(
                        i as f64 * dy,
                        (i + 1) as f64 * dy,
                        j as f64 * dy,
                        (j + 1) as f64 * dy,
                        l,
                        b,
                    ) * dy
                })
                .sum();
            assert!((s - 1.0).abs() < 1e-3, "slice {i}: {s}");
        }
    }

    #[test]
    fn weber_body_matrix_is_symmetric() {
        // Maxwell-Betti: adjacent slices must not be mis-ordered by round-off.
        let g = steel_pair();
        let o = WeberOptions {
            coupling_length_m: 0.007,
            local_fraction: 0.4,
            edge_softening: 0.15,
            fixed_line_load: None,
        };
        let w = Weber::new(&g.pinion, &Material::steel(), o);
        let b = g.face_width_m;
        let n = 9;
        let pts: Vec<FlankPoint> = (0..2 * n)
            .map(|i| FlankPoint {
                radius_m: if i < n { 0.048 } else { 0.050 },
                face_m: b * ((i % n) as f64 + 0.5) / n as f64,
                width_m: b / n as f64,
            })
            .collect();
        let m = 2 * n;
        let mut c = vec![0.0; m * m];
        w.body_matrix(&pts, &mut c);
        for i in 0..m {
            for j in 0..m {
                assert!((c[i * m + j] - c[j * m + i]).abs() <= 1e-12 * c[i * m + i]);
            }
        }
    }

    #[test]
    fn weber_tooth_is_stiffest_near_the_root_and_matches_iso_magnitude() {
        let g = steel_pair();
        let m = Material::steel();
        let root = tooth_parts(&g.pinion, &m, g.radius_at(Wheel::Pinion, g.s_start_m));
        let pitch = tooth_parts(&g.pinion, &m, g.pinion.pitch_radius_m);
        let tip = tooth_parts(&g.pinion, &m, g.pinion.tip_radius_m);
        assert!(root.total() < pitch.total() && pitch.total() < tip.total());
        // Single pair at the pitch point (two teeth, no Hertz) vs ISO c'_th / C_M: the
        // energy method without Hertz is stiffer than ISO's measured-corrected c', the
        // theoretical c'_th = 1/q' = 16.6 N/(mm um) is the right magnitude (within 40 %).
        let k_pair = 1.0 / (2.0 * pitch.total()) / 1e9; // N/(mm um)
        assert!(k_pair > 16.6 * 0.7 && k_pair < 16.6 * 1.6, "{k_pair}");
    }
}
