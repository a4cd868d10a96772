//! Loaded static transmission error (thesis ch. 6): load sharing between the tooth pairs in
//! contact and across the face, to compatibility, with geometric errors and misalignment.
//!
//! Per mesh position, the candidate contact points are the face slices of every tooth pair in
//! the active path. With loads `P >= 0` [N], the common approach `delta` [m] (rigid-body
//! rotation of the gear relative to the pinion along the line of action, positive = the gear
//! lags), the pair compliance `C` (block diagonal per tooth pair: pinion body + gear body +
//! contact) and the initial separations `g` (flank deviations, pitch errors, misalignment;
//! positive = separation):
//!
//! ```text
//! r = C P + g - delta 1 >= 0,   P >= 0,   P_i r_i = 0,   1^T P = F = T / r_b1
//! ```
//!
//! i.e. the convex QP `min 1/2 P^T C P + g^T P  s.t. P >= 0, 1^T P = F` whose multiplier is
//! `delta`. [`SolverMethod::Exact`] solves it with a primal active-set method (Lawson-Hanson
//! steps on the KKT system, one Cholesky per tooth-pair block, finite termination; warm-started
//! from the previous position). [`SolverMethod::Simplex`] is the thesis' modified Nelder-Mead
//! search on the tooth-pair loads (`gear::simplex`), with the face distribution of each pair
//! solved exactly for its load.
//!
//! Signs and outputs: TE in arcsec on the pinion follows `te-record/1`: `TE = -delta / r_b1`
//! (negative when the gear lags); TE along the line of action is reported as `delta` [um]
//! (positive = gear lags; the thesis' "positive for separation"). Mesh stiffness `k(theta)` is
//! the **tangent** `dF / d delta` at the solution (for a linear compliance and a fixed contact
//! pattern it equals `1^T C_AA^-1 1`); the secant `F / (delta - delta_0)` about the unloaded
//! (geometric) approach `delta_0 = min g` is also given. The dynamic model of Ozguven & Houser
//! uses `k_m` with `y_s = delta` (the loaded static TE) — see [`MeshExcitation`].

// Negated comparisons (`!(x > 0.0)`) are deliberate: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::compliance::{self, FlankPoint, HertzCtx, PairCompliance};
use super::effects::{Effect, ReliefShape, Term, WheelSel};
use super::geometry::{PairGeometry, Wheel};
use super::rig::{Rig, SolverMethod};
use super::simplex::{self, SimplexOptions};
use crate::formats::te_record::{Source, TeRecord, ARCSEC_PER_RAD};
use crate::limits;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Static TE failures.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SteError {
    #[error("compliance: {0}")]
    Compliance(String),
    #[error("effect {effect}: {message}")]
    Effect { effect: String, message: String },
    #[error("contact solve failed at pinion angle {theta_rad:.6} rad: {message}")]
    Solve { theta_rad: f64, message: String },
    #[error("{0}")]
    Input(String),
}

/// Model build options (override the rig's `[solver]` / `[compliance]` controls).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SteOptions {
    pub positions_per_mesh: Option<usize>,
    pub face_slices: Option<usize>,
    /// Torque for the `fixed` contact linearisation (None: the rig's reference or operating
    /// torque).
    pub reference_torque_nm: Option<f64>,
    /// Treat the pairs in contact as independent (the thesis' eq. 3.1) even when the compliance
    /// files carry the rim coupling between neighbour teeth.
    pub independent_pairs: bool,
}

/// Per-evaluation options.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalOptions {
    /// Solver (None: the rig's).
    pub method: Option<SolverMethod>,
    /// Extra global stiffness scale (multiplies the rig's `stiffness_scale`).
    pub stiffness_scale: f64,
    /// Keep per-pair / per-slice loads and the contact pattern.
    pub detail: bool,
    /// Solve one mesh cycle and tile it when no effect varies from tooth to tooth (exact for
    /// such cases: eccentricity is a uniform gap offset that only shifts delta).
    pub periodic_shortcut: bool,
    /// Apply `torque_fluctuation` quasi-statically (a slow-roll record with varying torque).
    pub quasi_static_torque: bool,
    /// Parallel over mesh cycles (rayon).
    pub parallel: bool,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            method: None,
            stiffness_scale: 1.0,
            detail: true,
            periodic_shortcut: true,
            quasi_static_torque: false,
            parallel: true,
        }
    }
}

impl EvalOptions {
    /// Cheapest evaluation: TE and stiffness only.
    pub fn fast() -> Self {
        EvalOptions {
            detail: false,
            ..Default::default()
        }
    }
}

/// Most tooth pairs in contact at once the solver supports (contact ratio < 4).
pub const MAX_PAIRS: usize = 4;

/// Results over the basic mesh period.
#[derive(Clone, Debug, PartialEq)]
pub struct SteResult {
    pub pinion_teeth: u32,
    pub gear_teeth: u32,
    pub torque_nm: f64,
    /// Transmitted load along the line of action F = T / r_b1 [N].
    pub load_n: f64,
    pub pinion_base_radius_m: f64,
    pub positions_per_mesh: usize,
    /// Pinion revolutions covered (the basic mesh period).
    pub pinion_revs: u64,
    /// Pinion angle of each position [rad], uniform from 0.
    pub theta_rad: Vec<f64>,
    /// Loaded approach delta [m] (positive = gear lags).
    pub approach_m: Vec<f64>,
    /// Unloaded (geometric) approach delta_0 = min gap [m].
    pub unloaded_approach_m: Vec<f64>,
    /// TE [arcsec], te-record/1 sign (= -delta / r_b1).
    pub te_arcsec: Vec<f64>,
    /// Tangent mesh stiffness dF/d delta [N/m].
    pub k_tangent_n_per_m: Vec<f64>,
    /// Secant mesh stiffness F / (delta - delta_0) [N/m].
    pub k_secant_n_per_m: Vec<f64>,
    /// Load transmitted at each position [N] (F unless torque fluctuates).
    pub position_load_n: Vec<f64>,
    /// Per position: loads of the pairs in contact [N] and their mesh numbers k (pinion tooth
    /// k mod z1 with gear tooth k mod z2), up to MAX_PAIRS, ordered by k descending (newest
    /// first). Empty unless `detail`.
    pub pair_load_n: Vec<[f64; MAX_PAIRS]>,
    pub pair_mesh: Vec<[i64; MAX_PAIRS]>,
    pub pair_count: Vec<u8>,
    /// Per position, per pair slot, per face slice: load [N] (detail only; len N * MAX_PAIRS *
    /// face_slices).
    pub face_load_n: Vec<f64>,
    /// Face slice centres [m].
    pub face_y_m: Vec<f64>,
    /// Contact pattern: maximum line load [N/m] over the period at each roll position of the
    /// path (rows: `pattern_s_m`) and face slice (columns). Detail only.
    pub pattern_s_m: Vec<f64>,
    pub contact_pattern_n_per_m: Vec<f64>,
    /// Solver statistics: total active-set (or simplex) iterations and seconds.
    pub iterations: u64,
    pub solve_seconds: f64,
    pub method: SolverMethod,
}

impl SteResult {
    /// TE along the line of action [um] (positive = gear lags).
    pub fn approach_um(&self) -> Vec<f64> {
        self.approach_m.iter().map(|d| d * 1e6).collect()
    }
    /// Peak-to-peak TE [arcsec].
    pub fn te_pp_arcsec(&self) -> f64 {
        let (lo, hi) = self
            .te_arcsec
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        hi - lo
    }
    /// Mean tangent mesh stiffness [N/m].
    pub fn mean_stiffness(&self) -> f64 {
        self.k_tangent_n_per_m.iter().sum::<f64>() / self.k_tangent_n_per_m.len().max(1) as f64
    }
    /// Amplitude [arcsec] of mesh harmonic h (pinion order h z1).
    pub fn mesh_harmonic_arcsec(&self, h: u32) -> f64 {
        crate::dsp::order_component(
            &self.te_arcsec,
            self.pinion_revs as f64,
            (h * self.pinion_teeth) as f64,
        )
        .amplitude
    }
    /// Order spectrum (pinion shaft orders) of TE [arcsec].
    pub fn spectrum(&self) -> Vec<crate::dsp::Line> {
        let m = self.te_arcsec.iter().sum::<f64>() / self.te_arcsec.len().max(1) as f64;
        let x: Vec<f64> = self.te_arcsec.iter().map(|v| v - m).collect();
        crate::dsp::order_spectrum(&x, self.pinion_revs as f64)
    }
    /// As a `te-record/1` (source = simulated, static).
    pub fn to_record(&self, note: &str) -> TeRecord {
        TeRecord {
            pinion_teeth: self.pinion_teeth,
            gear_teeth: self.gear_teeth,
            pinion_speed_hz: 0.0,
            pinion_torque_nm: self.torque_nm,
            source: Some(Source::Simulated),
            encoders: None,
            note: Some(note.to_string()),
            extra: vec![
                ("model".into(), "gearfe ste".into()),
                ("solver".into(), format!("{:?}", self.method).to_lowercase()),
                (
                    "positions_per_mesh".into(),
                    self.positions_per_mesh.to_string(),
                ),
            ],
            pinion_angle_rad: self.theta_rad.clone(),
            te_arcsec: self.te_arcsec.clone(),
        }
    }
    /// Mesh excitation tables for the dynamic model.
    pub fn excitation(&self) -> MeshExcitation {
        let mesh = 2.0 * PI / self.pinion_teeth as f64;
        MeshExcitation {
            pinion_angle_rad: self.theta_rad.clone(),
            mesh_phase: self.theta_rad.iter().map(|t| t / mesh).collect(),
            k_m_n_per_m: self.k_tangent_n_per_m.clone(),
            k_secant_n_per_m: self.k_secant_n_per_m.clone(),
            y_s_m: self.approach_m.clone(),
            e_m: self.unloaded_approach_m.clone(),
            w0_n: self.load_n,
            k_mean_n_per_m: self.mean_stiffness(),
            pinion_revs: self.pinion_revs,
        }
    }
}

/// Mesh excitation of the dynamic model over the basic period (Ozguven & Houser 1988):
/// `m_e x'' + c x' + k_m(t) x = k_m(t) y_s(t)` with `y_s` the loaded static TE along the line
/// of action and `y_s - e = W0 / k_secant`.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshExcitation {
    /// Pinion angle [rad].
    pub pinion_angle_rad: Vec<f64>,
    /// Mesh phase in mesh cycles (pinion angle / (2 pi / z1)), 0 .. meshes in the period.
    pub mesh_phase: Vec<f64>,
    /// Tangent mesh stiffness [N/m].
    pub k_m_n_per_m: Vec<f64>,
    /// Secant mesh stiffness [N/m].
    pub k_secant_n_per_m: Vec<f64>,
    /// Loaded static TE along the line of action [m], positive = gear lags.
    pub y_s_m: Vec<f64>,
    /// Unloaded (geometric) TE along the line of action [m].
    pub e_m: Vec<f64>,
    /// Static mesh load W0 [N].
    pub w0_n: f64,
    pub k_mean_n_per_m: f64,
    pub pinion_revs: u64,
}

/// Effect terms compiled for fast gap/compliance evaluation.
#[derive(Clone, Debug, Default)]
struct Compiled {
    /// Per wheel (0 pinion, 1 gear): profile deviation at each grid index m [m].
    prof: [Vec<f64>; 2],
    /// Per wheel: lead deviation at each face slice [m].
    lead: [Vec<f64>; 2],
    /// Per wheel, per tooth: (profile slope, fullness, lead slope) extras [m].
    per_tooth: [Vec<(f64, f64, f64)>; 2],
    /// Per wheel, per tooth: accumulated pitch deviation [m].
    pitch: [Vec<f64>; 2],
    /// Misalignment gap per face slice [m].
    mis: Vec<f64>,
    /// Eccentricities: (wheel, amplitude, phase).
    ecc: Vec<(Wheel, f64, f64)>,
    /// Compliance multipliers per wheel.
    scale: [f64; 2],
    /// Damaged teeth: (wheel, tooth, compliance factor).
    damage: Vec<(Wheel, u32, f64)>,
    /// Quasi-static torque fluctuation: (shaft, fraction, order, phase).
    torque: Vec<(Wheel, f64, f64, f64)>,
    tooth_varying: bool,
}

/// Precomputed static TE model of a rig.
pub struct SteModel {
    pub geometry: PairGeometry,
    pub compliance: PairCompliance,
    pub positions_per_mesh: usize,
    pub face_slices: usize,
    /// Path step per position ds = p_b / N [m].
    pub ds_m: f64,
    /// Last grid index on the path (s = s_start + m ds <= s_end).
    pub m_max: usize,
    pub face_y_m: Vec<f64>,
    /// Face slice widths [m] (tributary widths for file face points).
    pub face_w_m: Vec<f64>,
    /// Base body tables (unit scale): per m, nf x nf.
    body: [Vec<f64>; 2],
    /// Contact compliance per unit width per m (secant at the fixed load; linear models).
    contact: [Vec<f64>; 2],
    /// Rim coupling between adjacent pairs (per wheel, unit scale): for each m with m + npm on
    /// the path, the nf x nf block, row i = the older pair's (at m + npm) face slice i, column
    /// j = the newer pair's (at m) face slice j; symmetrised (Maxwell-Betti). Empty: none.
    coupling: [Vec<f64>; 2],
    /// Whether the exact solve couples adjacent pairs through `coupling`.
    pub rim_coupling: bool,
    /// The remarks on the coupling among `warnings` (dropped when it is switched off).
    coupling_warnings: Vec<String>,
    radius: [Vec<f64>; 2],
    hertz: [Vec<HertzCtx>; 2],
    pub linear: bool,
    pub method: SolverMethod,
    pub simplex_tolerance: f64,
    pub simplex_max_iterations: usize,
    /// Rig stiffness scale.
    pub stiffness_scale: f64,
    /// Young's moduli of the rig wheels [Pa] (for the `modulus` effect).
    pub youngs_pa: [f64; 2],
    pub warnings: Vec<String>,
}

impl SteModel {
    /// Build from a rig (compliance tables over the path, once).
    pub fn new(rig: &Rig, opts: &SteOptions) -> Result<SteModel, SteError> {
        let comp =
            compliance::from_rig(rig, opts.reference_torque_nm).map_err(SteError::Compliance)?;
        let npm = opts
            .positions_per_mesh
            .unwrap_or(rig.file.solver.positions_per_mesh);
        let nf = opts.face_slices.unwrap_or(rig.file.compliance.face_slices);
        if !(4..=limits::MAX_POSITIONS_PER_MESH).contains(&npm) {
            return Err(SteError::Input(format!(
                "positions per mesh {npm}: expected 4..={}",
                limits::MAX_POSITIONS_PER_MESH
            )));
        }
        if !(1..=limits::MAX_FACE_SLICES).contains(&nf) {
            return Err(SteError::Input(format!(
                "face slices {nf}: expected 1..={}",
                limits::MAX_FACE_SLICES
            )));
        }
        let (z1, z2) = (rig.geometry.pinion.teeth, rig.geometry.gear.teeth);
        limits::check_ste_positions(limits::basic_period_samples(npm, z1, z2))
            .map_err(|m| SteError::Input(format!("positions per mesh {npm}: {m}")))?;
        let g = rig.geometry.clone();
        if g.base_helix_angle_rad.abs() > 1e-12 {
            return Err(SteError::Input(
                "helical gears: the geometry is supported, the static TE solver is spur-only for now"
                    .into(),
            ));
        }
        if g.contact_ratio >= MAX_PAIRS as f64 - 1e-9 {
            return Err(SteError::Input(format!(
                "contact ratio {:.3} needs more than {MAX_PAIRS} pairs",
                g.contact_ratio
            )));
        }
        let mut m = SteModel::with_compliance(g, comp, npm, nf)?;
        if opts.independent_pairs {
            m.rim_coupling = false;
            // The coupling remarks of `with_compliance` no longer apply.
            let notes = std::mem::take(&mut m.coupling_warnings);
            m.warnings.retain(|w| !notes.contains(w));
        }
        if m.rim_coupling && m.geometry.contact_ratio > 2.0 {
            m.warnings.push(format!(
                "contact ratio {:.3} > 2: pairs two meshes apart are not coupled through the rim (adjacent pairs are)",
                m.geometry.contact_ratio
            ));
        }
        m.method = rig.file.solver.method;
        if m.rim_coupling && m.method == SolverMethod::Simplex {
            m.warnings.push(
                "the simplex solver treats the pairs as independent; the files' rim coupling is used by the exact solver only".into(),
            );
        }
        m.simplex_tolerance = rig.file.solver.simplex_tolerance;
        m.simplex_max_iterations = rig.file.solver.simplex_max_iterations;
        m.stiffness_scale = rig.file.compliance.stiffness_scale;
        m.youngs_pa = [
            rig.pinion_material.youngs_modulus_pa,
            rig.gear_material.youngs_modulus_pa,
        ];
        Ok(m)
    }

    /// Build from geometry and compliance sources.
    pub fn with_compliance(
        g: PairGeometry,
        comp: PairCompliance,
        npm: usize,
        nf: usize,
    ) -> Result<SteModel, SteError> {
        let ds = g.base_pitch_m / npm as f64;
        let m_max = ((g.path_length_m() / ds) + 1e-9).floor() as usize;
        let (face_y, face_w) = comp.face_layout(g.face_width_m, nf);
        let nf = face_y.len();
        let mut body = [Vec::new(), Vec::new()];
        let mut contact = [Vec::new(), Vec::new()];
        let mut radius = [Vec::new(), Vec::new()];
        let mut hertz = [Vec::new(), Vec::new()];
        let linear = comp.linear();
        for (k, wheel) in [Wheel::Pinion, Wheel::Gear].into_iter().enumerate() {
            let src = match wheel {
                Wheel::Pinion => &comp.pinion,
                Wheel::Gear => &comp.gear,
            };
            let mut tab = vec![0.0; (m_max + 1) * nf * nf];
            let mut pts = vec![
                FlankPoint {
                    radius_m: 0.0,
                    face_m: 0.0,
                    width_m: 0.0
                };
                nf
            ];
            for mi in 0..=m_max {
                let s = g.s_start_m + mi as f64 * ds;
                let r = g.radius_at(wheel, s);
                for (f, p) in pts.iter_mut().enumerate() {
                    *p = FlankPoint {
                        radius_m: r,
                        face_m: face_y[f],
                        width_m: face_w[f],
                    };
                }
                src.body_matrix(&pts, &mut tab[mi * nf * nf..(mi + 1) * nf * nf]);
                let hz = comp.hertz(&g, wheel, s);
                // For linear models the load argument is ignored.
                let w_nominal = 1e4;
                contact[k].push(src.contact(r, w_nominal, &hz).0);
                radius[k].push(r);
                hertz[k].push(hz);
            }
            // Symmetrise (the file source is, the analytic ones are by construction).
            for mi in 0..=m_max {
                let blk = &mut tab[mi * nf * nf..(mi + 1) * nf * nf];
                for i in 0..nf {
                    for j in 0..i {
                        let a = 0.5 * (blk[i * nf + j] + blk[j * nf + i]);
                        blk[i * nf + j] = a;
                        blk[j * nf + i] = a;
                    }
                }
            }
            body[k] = tab;
        }
        // Rim coupling of adjacent pairs (pairs one base pitch apart: m and m + npm).
        let mut coupling = [Vec::new(), Vec::new()];
        let mut coupling_warnings = Vec::new();
        if m_max >= npm {
            let pts_at = |wheel: Wheel, mi: usize| -> Vec<FlankPoint> {
                let r = g.radius_at(wheel, g.s_start_m + mi as f64 * ds);
                (0..nf)
                    .map(|f| FlankPoint {
                        radius_m: r,
                        face_m: face_y[f],
                        width_m: face_w[f],
                    })
                    .collect()
            };
            for (k, wheel) in [Wheel::Pinion, Wheel::Gear].into_iter().enumerate() {
                let src = match wheel {
                    Wheel::Pinion => &comp.pinion,
                    Wheel::Gear => &comp.gear,
                };
                let n_m = m_max + 1 - npm;
                let mut tab = vec![0.0; n_m * nf * nf];
                let (mut fwd, mut rev) = (vec![0.0; nf * nf], vec![0.0; nf * nf]);
                let p0 = pts_at(wheel, 0);
                let has = [1, -1].map(|o| src.neighbour_matrix(o, &p0, &p0, &mut fwd));
                if has[0] != has[1] {
                    coupling_warnings.push(format!(
                        "{} compliance has the rim coupling of one neighbour only; it is not used for this wheel",
                        wheel.as_str()
                    ));
                }
                let mut ok = has[0] && has[1];
                for mi in 0..n_m {
                    let (pa, pb) = (pts_at(wheel, mi), pts_at(wheel, mi + npm));
                    // The older pair's tooth is the newer one's neighbour on the side where the
                    // path meets the flank at a larger radius (+1 if it rises towards its tip).
                    let off = if pb[0].radius_m > pa[0].radius_m {
                        1
                    } else {
                        -1
                    };
                    if !ok {
                        break;
                    }
                    ok &= src.neighbour_matrix(off, &pb, &pa, &mut fwd);
                    ok &= src.neighbour_matrix(-off, &pa, &pb, &mut rev);
                    let blk = &mut tab[mi * nf * nf..(mi + 1) * nf * nf];
                    for i in 0..nf {
                        for j in 0..nf {
                            blk[i * nf + j] = 0.5 * (fwd[i * nf + j] + rev[j * nf + i]);
                        }
                    }
                }
                if ok {
                    coupling[k] = tab;
                }
            }
        }
        let rim_coupling = coupling.iter().any(|c| !c.is_empty());
        if coupling.iter().any(|c| c.is_empty()) && rim_coupling {
            let (with, without) = if coupling[0].is_empty() {
                ("gear", "pinion")
            } else {
                ("pinion", "gear")
            };
            coupling_warnings.push(format!(
                "only the {with}'s compliance carries the rim coupling: the pairs are coupled through the {with}'s rim, not the {without}'s"
            ));
        }
        let warnings: Vec<String> = comp
            .warnings
            .iter()
            .chain(&coupling_warnings)
            .cloned()
            .collect();
        Ok(SteModel {
            geometry: g,
            compliance: comp,
            positions_per_mesh: npm,
            face_slices: nf,
            ds_m: ds,
            m_max,
            face_y_m: face_y,
            face_w_m: face_w,
            body,
            contact,
            coupling,
            rim_coupling,
            radius,
            hertz,
            linear,
            method: SolverMethod::Exact,
            simplex_tolerance: 1e-10,
            simplex_max_iterations: 2000,
            stiffness_scale: 1.0,
            youngs_pa: [210e9, 210e9],
            warnings,
            coupling_warnings,
        })
    }

    /// Positions of one evaluation: positions per mesh x lcm(z1, z2) (bounded by
    /// `limits::MAX_STE_POSITIONS` at build).
    pub fn positions_per_basic_period(&self) -> usize {
        self.positions_per_mesh * self.geometry.basic_period_meshes() as usize
    }

    /// Check a torque sweep of `torques` evaluations against `limits` (count, and the
    /// positions written in all).
    pub fn check_torque_sweep(&self, torques: usize) -> Result<(), String> {
        limits::check_torque_sweep(torques, self.positions_per_basic_period())
    }

    /// Pinion angle step [rad].
    pub fn step_rad(&self) -> f64 {
        self.geometry.mesh_angle_rad() / self.positions_per_mesh as f64
    }

    fn compile(&self, effects: &[Effect], quasi_static_torque: bool) -> Result<Compiled, SteError> {
        let g = &self.geometry;
        let nf = self.face_slices;
        let z = [g.pinion.teeth as usize, g.gear.teeth as usize];
        let b = g.face_width_m;
        let mut c = Compiled {
            prof: [vec![0.0; self.m_max + 1], vec![0.0; self.m_max + 1]],
            lead: [vec![0.0; nf], vec![0.0; nf]],
            per_tooth: [vec![(0.0, 0.0, 0.0); z[0]], vec![(0.0, 0.0, 0.0); z[1]]],
            pitch: [vec![0.0; z[0]], vec![0.0; z[1]]],
            mis: vec![0.0; nf],
            scale: [1.0, 1.0],
            ..Default::default()
        };
        let xi = |w: usize, m: usize| {
            let xp = m as f64 * self.ds_m / g.path_length_m();
            if w == 0 {
                xp
            } else {
                1.0 - xp
            }
        };
        let eta: Vec<f64> = self.face_y_m.iter().map(|y| y / b).collect();
        let wheels = |s: WheelSel| -> Vec<usize> {
            [0usize, 1]
                .into_iter()
                .filter(|&w| s.includes(if w == 0 { Wheel::Pinion } else { Wheel::Gear }))
                .collect()
        };
        let bad = |e: &Effect, m: String| SteError::Effect {
            effect: e.name().to_string(),
            message: m,
        };
        let per_tooth_len = |e: &Effect, w: usize, v: &Vec<f64>| -> Result<(), SteError> {
            if v.len() != z[w] {
                return Err(bad(
                    e,
                    format!(
                        "{} per-tooth values, the {} has {} teeth",
                        v.len(),
                        if w == 0 { "pinion" } else { "gear" },
                        z[w]
                    ),
                ));
            }
            Ok(())
        };
        for e in effects {
            e.validate().map_err(|m| bad(e, m))?;
            match e {
                Effect::ProfileSlope {
                    deviation_m,
                    wheel,
                    per_tooth_m,
                } => {
                    for w in wheels(*wheel) {
                        for m in 0..=self.m_max {
                            c.prof[w][m] += deviation_m * (xi(w, m) - 0.5);
                        }
                        if let Some(v) = per_tooth_m {
                            per_tooth_len(e, w, v)?;
                            for (t, d) in v.iter().enumerate() {
                                c.per_tooth[w][t].0 += d;
                            }
                            c.tooth_varying = true;
                        }
                    }
                }
                Effect::ProfileCurvature {
                    fullness_m,
                    wheel,
                    per_tooth_m,
                } => {
                    for w in wheels(*wheel) {
                        for m in 0..=self.m_max {
                            let x = xi(w, m);
                            c.prof[w][m] -= fullness_m * 4.0 * x * (1.0 - x);
                        }
                        if let Some(v) = per_tooth_m {
                            per_tooth_len(e, w, v)?;
                            for (t, d) in v.iter().enumerate() {
                                c.per_tooth[w][t].1 += d;
                            }
                            c.tooth_varying = true;
                        }
                    }
                }
                Effect::TipRelief {
                    amount_m,
                    start_roll_fraction,
                    wheel,
                    shape,
                } => {
                    let p = match shape {
                        ReliefShape::Linear => 1,
                        ReliefShape::Parabolic => 2,
                    };
                    for w in wheels(*wheel) {
                        for m in 0..=self.m_max {
                            let x = xi(w, m);
                            if x > *start_roll_fraction {
                                c.prof[w][m] += amount_m
                                    * ((x - start_roll_fraction) / (1.0 - start_roll_fraction))
                                        .powi(p);
                            }
                        }
                    }
                }
                Effect::LeadCrowning { amount_m, wheel } => {
                    for w in wheels(*wheel) {
                        for (f, et) in eta.iter().enumerate() {
                            c.lead[w][f] += amount_m * (2.0 * et - 1.0).powi(2);
                        }
                    }
                }
                Effect::LeadSlope {
                    deviation_m,
                    wheel,
                    per_tooth_m,
                } => {
                    for w in wheels(*wheel) {
                        for (f, et) in eta.iter().enumerate() {
                            c.lead[w][f] += deviation_m * (et - 0.5);
                        }
                        if let Some(v) = per_tooth_m {
                            per_tooth_len(e, w, v)?;
                            for (t, d) in v.iter().enumerate() {
                                c.per_tooth[w][t].2 += d;
                            }
                            c.tooth_varying = true;
                        }
                    }
                }
                Effect::Misalignment {
                    slope_m_per_m,
                    centre_slope_m_per_m,
                } => {
                    let s =
                        slope_m_per_m + centre_slope_m_per_m * g.operating_pressure_angle_rad.sin();
                    for (f, y) in self.face_y_m.iter().enumerate() {
                        c.mis[f] += s * (y - 0.5 * b);
                    }
                }
                Effect::EccentricityPinion {
                    amplitude_m,
                    phase_rad,
                } => c.ecc.push((Wheel::Pinion, *amplitude_m, *phase_rad)),
                Effect::EccentricityGear {
                    amplitude_m,
                    phase_rad,
                } => c.ecc.push((Wheel::Gear, *amplitude_m, *phase_rad)),
                Effect::PitchErrorRandom {
                    std_m,
                    wheel,
                    seed,
                    values_m,
                } => {
                    for w in wheels(*wheel) {
                        let single: Vec<f64> = match values_m {
                            Some(v) => {
                                per_tooth_len(e, w, v)?;
                                v.clone()
                            }
                            None => {
                                let mut rng = super::effects::SplitMix64(
                                    seed.wrapping_mul(0x9E37_79B9).wrapping_add(w as u64),
                                );
                                (0..z[w]).map(|_| std_m * rng.normal()).collect()
                            }
                        };
                        let mean = single.iter().sum::<f64>() / z[w] as f64;
                        let mut acc = 0.0;
                        let mut accs = Vec::with_capacity(z[w]);
                        for s in &single {
                            acc += s - mean;
                            accs.push(acc);
                        }
                        let am = accs.iter().sum::<f64>() / z[w] as f64;
                        for (t, a) in accs.iter().enumerate() {
                            c.pitch[w][t] += a - am;
                        }
                        c.tooth_varying = true;
                    }
                }
                Effect::AccumulatedPitch { wheel, values_m } => {
                    for w in wheels(*wheel) {
                        per_tooth_len(e, w, values_m)?;
                        let am = values_m.iter().sum::<f64>() / z[w] as f64;
                        for (t, a) in values_m.iter().enumerate() {
                            c.pitch[w][t] += a - am;
                        }
                        c.tooth_varying = true;
                    }
                }
                Effect::ToothDamage {
                    tooth_index,
                    stiffness_loss,
                    wheel,
                } => {
                    for w in wheels(*wheel) {
                        if *tooth_index as usize >= z[w] {
                            return Err(bad(e, format!("tooth_index {tooth_index} >= {}", z[w])));
                        }
                        let wh = if w == 0 { Wheel::Pinion } else { Wheel::Gear };
                        c.damage
                            .push((wh, *tooth_index, 1.0 / (1.0 - stiffness_loss)));
                        c.tooth_varying = true;
                    }
                }
                Effect::Modulus {
                    youngs_modulus_pa,
                    wheel,
                } => {
                    for w in wheels(*wheel) {
                        c.scale[w] *= self.youngs_pa[w] / youngs_modulus_pa;
                    }
                }
                Effect::TorqueFluctuation {
                    fraction,
                    phase_rad,
                    order,
                    shaft,
                } if quasi_static_torque => {
                    c.torque.push((*shaft, *fraction, *order, *phase_rad));
                }
                // Dynamic and measurement terms are not applied by the static model.
                e => debug_assert!(e.term() != Term::Static),
            }
        }
        if !c.torque.is_empty() {
            c.tooth_varying = true;
        }
        Ok(c)
    }

    /// Evaluate the model at `torque_nm` with the effect set `effects` (the full set: the rig's
    /// known errors are not added implicitly; use `Rig::all_effects`).
    pub fn evaluate(
        &self,
        torque_nm: f64,
        effects: &[Effect],
        opts: &EvalOptions,
    ) -> Result<SteResult, SteError> {
        let t0 = std::time::Instant::now();
        if !(torque_nm.is_finite() && torque_nm > 0.0) {
            return Err(SteError::Input(format!(
                "torque {torque_nm} N m: must be > 0 (the pinion drives)"
            )));
        }
        limits::DRIVING_TORQUE_NM
            .check(torque_nm)
            .map_err(|m| SteError::Input(format!("torque: {m}")))?;
        let scale_global = self.stiffness_scale * opts.stiffness_scale;
        if !(scale_global.is_finite() && scale_global > 0.0) {
            return Err(SteError::Input("stiffness scale must be > 0".into()));
        }
        let comp = self.compile(effects, opts.quasi_static_torque)?;
        let g = &self.geometry;
        let method = opts.method.unwrap_or(self.method);
        let npm = self.positions_per_mesh;
        let revs = g.basic_period_pinion_revs();
        let meshes = g.basic_period_meshes() as usize;
        let n_total = npm * meshes;
        let load = torque_nm / g.pinion.base_radius_m;
        let tables = Tables::build(self, &comp, scale_global)?;
        let shortcut = opts.periodic_shortcut && !comp.tooth_varying;
        let n_solve = if shortcut { npm } else { n_total };
        // Chunks of one mesh cycle each, cold-started (the solution is unique, so chunking only
        // changes round-off).
        let chunks: Vec<usize> = (0..n_solve.div_ceil(npm)).collect();
        let run = |c: usize| -> Result<Vec<PosOut>, SteError> {
            let mut ws = Workspace::new(self.face_slices);
            let lo = c * npm;
            let hi = ((c + 1) * npm).min(n_solve);
            let mut out = Vec::with_capacity(hi - lo);
            let mut prev: Vec<(i64, f64)> = Vec::new();
            for i in lo..hi {
                let p = self.solve_position(
                    i,
                    load,
                    &comp,
                    &tables,
                    method,
                    &mut ws,
                    &prev,
                    opts.detail,
                )?;
                prev.clear();
                for b in 0..p.n {
                    prev.push((p.mesh[b], p.pair_load[b]));
                }
                out.push(p);
            }
            Ok(out)
        };
        let parts: Vec<Result<Vec<PosOut>, SteError>> = if opts.parallel && chunks.len() > 1 {
            chunks.par_iter().map(|&c| run(c)).collect()
        } else {
            chunks.iter().map(|&c| run(c)).collect()
        };
        let mut sol = Vec::with_capacity(n_solve);
        for p in parts {
            sol.extend(p?);
        }
        let nf = self.face_slices;
        let step = self.step_rad();
        let rb1 = g.pinion.base_radius_m;
        let mut r = SteResult {
            pinion_teeth: g.pinion.teeth,
            gear_teeth: g.gear.teeth,
            torque_nm,
            load_n: load,
            pinion_base_radius_m: rb1,
            positions_per_mesh: npm,
            pinion_revs: revs,
            theta_rad: (0..n_total).map(|i| i as f64 * step).collect(),
            approach_m: Vec::with_capacity(n_total),
            unloaded_approach_m: Vec::with_capacity(n_total),
            te_arcsec: Vec::with_capacity(n_total),
            k_tangent_n_per_m: Vec::with_capacity(n_total),
            k_secant_n_per_m: Vec::with_capacity(n_total),
            position_load_n: Vec::with_capacity(n_total),
            pair_load_n: Vec::new(),
            pair_mesh: Vec::new(),
            pair_count: Vec::new(),
            face_load_n: Vec::new(),
            face_y_m: self.face_y_m.clone(),
            pattern_s_m: Vec::new(),
            contact_pattern_n_per_m: Vec::new(),
            iterations: sol.iter().map(|p| p.iterations as u64).sum(),
            solve_seconds: 0.0,
            method,
        };
        if opts.detail {
            r.pattern_s_m = (0..=self.m_max)
                .map(|m| g.s_start_m + m as f64 * self.ds_m)
                .collect();
            r.contact_pattern_n_per_m = vec![0.0; (self.m_max + 1) * nf];
        }
        for i in 0..n_total {
            let p = &sol[i % n_solve];
            // Shortcut: position i repeats position i mod npm, i / npm meshes later.
            let shift = (i / n_solve) as i64 * (n_solve / npm) as i64;
            let theta = i as f64 * step;
            let ecc: f64 = comp
                .ecc
                .iter()
                .map(|&(w, a, ph)| {
                    let th = match w {
                        Wheel::Pinion => theta,
                        Wheel::Gear => theta / g.ratio(),
                    };
                    a * (th + ph).cos()
                })
                .sum();
            let d = p.delta + ecc;
            let d0 = p.delta0 + ecc;
            r.approach_m.push(d);
            r.unloaded_approach_m.push(d0);
            r.te_arcsec.push(-d / rb1 * ARCSEC_PER_RAD);
            r.k_tangent_n_per_m.push(p.k_tangent);
            r.k_secant_n_per_m.push(if d - d0 > 0.0 {
                p.load / (d - d0)
            } else {
                p.k_tangent
            });
            r.position_load_n.push(p.load);
            if opts.detail {
                let mut loads = [0.0; MAX_PAIRS];
                let mut mesh = [0i64; MAX_PAIRS];
                for b in 0..p.n {
                    loads[b] = p.pair_load[b];
                    mesh[b] = p.mesh[b] + shift;
                }
                r.pair_load_n.push(loads);
                r.pair_mesh.push(mesh);
                r.pair_count.push(p.n as u8);
                let mut fl = vec![0.0; MAX_PAIRS * nf];
                for b in 0..p.n {
                    fl[b * nf..(b + 1) * nf].copy_from_slice(&p.face[b * nf..(b + 1) * nf]);
                    let m = p.grid[b];
                    for f in 0..nf {
                        let w = p.face[b * nf + f] / self.face_w_m[f];
                        let cell = &mut r.contact_pattern_n_per_m[m * nf + f];
                        *cell = cell.max(w);
                    }
                }
                r.face_load_n.extend(fl);
            }
        }
        r.solve_seconds = t0.elapsed().as_secs_f64();
        // Never a non-finite answer (issue 21): every table that is printed or written.
        let bad = r
            .te_arcsec
            .iter()
            .chain(&r.k_tangent_n_per_m)
            .chain(&r.k_secant_n_per_m)
            .chain(&r.position_load_n)
            .any(|v| !v.is_finite());
        if bad {
            return Err(SteError::Input(format!(
                "torque {torque_nm} N m: the static TE is not finite (inputs outside a gear \
                 pair's range?)"
            )));
        }
        Ok(r)
    }

    /// Solve one position.
    #[allow(clippy::too_many_arguments)]
    fn solve_position(
        &self,
        i: usize,
        load: f64,
        comp: &Compiled,
        tab: &Tables,
        method: SolverMethod,
        ws: &mut Workspace,
        prev: &[(i64, f64)],
        detail: bool,
    ) -> Result<PosOut, SteError> {
        let g = &self.geometry;
        let npm = self.positions_per_mesh as i64;
        let nf = self.face_slices;
        let ii = i as i64;
        let m_max = self.m_max as i64;
        let theta = i as f64 * self.step_rad();
        let mut f_load = load;
        for &(shaft, frac, order, ph) in &comp.torque {
            let th = match shaft {
                Wheel::Pinion => theta,
                Wheel::Gear => theta / g.ratio(),
            };
            f_load *= 1.0 + frac * (order * th + ph).cos();
        }
        // Pairs in contact: k with m = i - k npm in [0, m_max], newest (largest k) first.
        let k_hi = ii.div_euclid(npm);
        let k_lo = (ii - m_max + npm - 1).div_euclid(npm);
        let z = [g.pinion.teeth as i64, g.gear.teeth as i64];
        let mut n = 0;
        let mut blocks: [BlockDesc; MAX_PAIRS] = Default::default();
        let mut k = k_hi;
        while k >= k_lo && n < MAX_PAIRS {
            let m = (ii - k * npm) as usize;
            let tp = k.rem_euclid(z[0]) as usize;
            let tg = k.rem_euclid(z[1]) as usize;
            let damaged = comp.damage.iter().any(|&(w, t, _)| match w {
                Wheel::Pinion => t as usize == tp,
                Wheel::Gear => t as usize == tg,
            });
            blocks[n] = BlockDesc {
                mesh: k,
                m,
                tp,
                tg,
                damaged,
            };
            n += 1;
            k -= 1;
        }
        if n == 0 {
            return Err(SteError::Solve {
                theta_rad: theta,
                message: "no tooth pair in contact (contact ratio < 1?)".into(),
            });
        }
        // Gaps.
        let (xi_span, b_face) = (g.path_length_m(), g.face_width_m);
        let _ = b_face;
        ws.gap.iter_mut().for_each(|v| *v = 0.0);
        let mut delta0 = f64::INFINITY;
        for (bi, bd) in blocks.iter().enumerate().take(n) {
            let xp = bd.m as f64 * self.ds_m / xi_span;
            let xg = 1.0 - xp;
            let (ps, pf, pl) = comp.per_tooth[0][bd.tp];
            let (gs, gf, gl) = comp.per_tooth[1][bd.tg];
            let base = comp.prof[0][bd.m]
                + comp.prof[1][bd.m]
                + comp.pitch[0][bd.tp]
                + comp.pitch[1][bd.tg]
                + ps * (xp - 0.5)
                - pf * 4.0 * xp * (1.0 - xp)
                + gs * (xg - 0.5)
                - gf * 4.0 * xg * (1.0 - xg);
            for f in 0..nf {
                let eta = self.face_y_m[f] / g.face_width_m;
                let v = base
                    + comp.lead[0][f]
                    + comp.lead[1][f]
                    + comp.mis[f]
                    + (pl + gl) * (eta - 0.5);
                ws.gap[bi * nf + f] = v;
                delta0 = delta0.min(v);
            }
        }
        // Warm start: previous pair loads by mesh number.
        let mut warm = [0.0; MAX_PAIRS];
        let mut have_warm = false;
        for (bi, bd) in blocks.iter().enumerate().take(n) {
            if let Some(&(_, l)) = prev.iter().find(|(k, _)| *k == bd.mesh) {
                warm[bi] = l;
                have_warm |= l > 0.0;
            }
        }
        let mut out = PosOut {
            n,
            mesh: [0; MAX_PAIRS],
            grid: [0; MAX_PAIRS],
            pair_load: [0.0; MAX_PAIRS],
            face: vec![0.0; if detail { n * nf } else { 0 }],
            delta: 0.0,
            delta0,
            k_tangent: 0.0,
            load: f_load,
            iterations: 0,
        };
        let (delta, kt, iters) = match method {
            SolverMethod::Exact => self
                .exact(
                    &blocks[..n],
                    f_load,
                    comp,
                    tab,
                    ws,
                    if have_warm { Some(&warm[..n]) } else { None },
                )
                .map_err(|message| SteError::Solve {
                    theta_rad: theta,
                    message,
                })?,
            SolverMethod::Simplex => self
                .simplex(
                    &blocks[..n],
                    f_load,
                    comp,
                    tab,
                    ws,
                    if have_warm { Some(&warm[..n]) } else { None },
                )
                .map_err(|message| SteError::Solve {
                    theta_rad: theta,
                    message,
                })?,
        };
        out.delta = delta;
        out.k_tangent = kt;
        out.iterations = iters;
        for (bi, bd) in blocks.iter().enumerate().take(n) {
            out.mesh[bi] = bd.mesh;
            out.grid[bi] = bd.m;
            out.pair_load[bi] = ws.x[bi * nf..(bi + 1) * nf].iter().sum();
            if detail {
                out.face[bi * nf..(bi + 1) * nf].copy_from_slice(&ws.x[bi * nf..(bi + 1) * nf]);
            }
        }
        Ok(out)
    }

    /// Block matrix (full, row-major) for block `bd` into `dst` with contact compliance from
    /// the current loads `x` (nonlinear) or the tables (linear). `tangent` selects the tangent
    /// contact compliance (for k_t).
    #[allow(clippy::too_many_arguments)]
    fn block_matrix(
        &self,
        bd: &BlockDesc,
        comp: &Compiled,
        tab: &Tables,
        x: &[f64],
        tangent: bool,
        dst: &mut [f64],
    ) {
        let nf = self.face_slices;
        let (fp, fg) = tab.factors(bd, comp);
        let sc = tab.scale_global_inv;
        let bp = &self.body[0][bd.m * nf * nf..(bd.m + 1) * nf * nf];
        let bg = &self.body[1][bd.m * nf * nf..(bd.m + 1) * nf * nf];
        for i in 0..nf * nf {
            dst[i] = sc * (fp * bp[i] + fg * bg[i]);
        }
        for f in 0..nf {
            let dy = self.face_w_m[f];
            let (cp, cg) = if self.linear {
                (self.contact[0][bd.m], self.contact[1][bd.m])
            } else {
                let w = (x[f] / dy).max(1.0);
                let a =
                    self.compliance
                        .pinion
                        .contact(self.radius[0][bd.m], w, &self.hertz[0][bd.m]);
                let b = self
                    .compliance
                    .gear
                    .contact(self.radius[1][bd.m], w, &self.hertz[1][bd.m]);
                if tangent {
                    (a.1, b.1)
                } else {
                    (a.0, b.0)
                }
            };
            dst[f * nf + f] += sc * (fp * cp + fg * cg) / dy;
        }
    }

    /// Exact active-set solve. Returns (delta, tangent stiffness, iterations); loads in ws.x.
    fn exact(
        &self,
        blocks: &[BlockDesc],
        load: f64,
        comp: &Compiled,
        tab: &Tables,
        ws: &mut Workspace,
        warm: Option<&[f64]>,
    ) -> Result<(f64, f64, usize), String> {
        let nf = self.face_slices;
        let nb = blocks.len();
        if self.rim_coupling && nb > 1 {
            return self.exact_coupled(blocks, load, comp, tab, ws, warm);
        }
        if self.linear {
            for (b, bd) in blocks.iter().enumerate() {
                let (c, l, u) = tab.block(bd, comp);
                ws.set_block(b, c, Some((l, u)));
            }
            return ws.active_set(nb, nf, load, warm);
        }
        // Nonlinear contact: secant fixed point, one block per pair.
        let mut mat = vec![0.0; nf * nf];
        let mut fill = |w: &mut Workspace, x: &[f64], tangent: bool| {
            for (b, bd) in blocks.iter().enumerate() {
                self.block_matrix(bd, comp, tab, &x[b * nf..(b + 1) * nf], tangent, &mut mat);
                w.set_block(b, &mat, None);
            }
        };
        secant_fixed_point(ws, nb, nf, load, warm, &mut fill)
    }

    /// Full compliance matrix of the pairs in contact (nb nf square, row-major): the pair blocks
    /// on the diagonal (contact compliance from the loads `x` when nonlinear; tangent or
    /// secant), the rim coupling between pairs one mesh apart off it.
    #[allow(clippy::too_many_arguments)]
    fn coupled_matrix(
        &self,
        blocks: &[BlockDesc],
        comp: &Compiled,
        tab: &Tables,
        x: &[f64],
        tangent: bool,
        tmp: &mut [f64],
        mat: &mut [f64],
    ) {
        let nf = self.face_slices;
        let n = blocks.len() * nf;
        mat[..n * n].iter_mut().for_each(|v| *v = 0.0);
        for (b, bd) in blocks.iter().enumerate() {
            let blk: &[f64] = if self.linear {
                tab.block(bd, comp).0
            } else {
                self.block_matrix(bd, comp, tab, &x[b * nf..(b + 1) * nf], tangent, tmp);
                tmp
            };
            for i in 0..nf {
                for j in 0..nf {
                    mat[(b * nf + i) * n + b * nf + j] = blk[i * nf + j];
                }
            }
        }
        let sc = tab.scale_global_inv;
        let w = [tab.scale[0] * sc, tab.scale[1] * sc];
        for (a, ba) in blocks.iter().enumerate() {
            for (b, bb) in blocks.iter().enumerate() {
                // b the older pair, one mesh behind a: m_b = m_a + npm.
                if bb.mesh + 1 != ba.mesh {
                    continue;
                }
                for (k, tabk) in self.coupling.iter().enumerate() {
                    if tabk.is_empty() {
                        continue;
                    }
                    let blk = &tabk[ba.m * nf * nf..(ba.m + 1) * nf * nf];
                    for i in 0..nf {
                        for j in 0..nf {
                            let v = w[k] * blk[i * nf + j];
                            mat[(b * nf + i) * n + a * nf + j] += v;
                            mat[(a * nf + j) * n + b * nf + i] += v;
                        }
                    }
                }
            }
        }
    }

    /// Exact active-set solve with the pairs coupled through the rim: one block of all pairs'
    /// face slices. Returns (delta, tangent stiffness, iterations); loads in ws.x.
    fn exact_coupled(
        &self,
        blocks: &[BlockDesc],
        load: f64,
        comp: &Compiled,
        tab: &Tables,
        ws: &mut Workspace,
        warm: Option<&[f64]>,
    ) -> Result<(f64, f64, usize), String> {
        let nf = self.face_slices;
        let nb = blocks.len();
        let n = nb * nf;
        let mut wf = match ws.full.take() {
            Some(w) if w.nf == n => w,
            _ => Box::new(Workspace::new(n)),
        };
        wf.gap[..n].copy_from_slice(&ws.gap[..n]);
        // Scratch kept in the caller's workspace (the assembly runs at every position).
        let (mat, tmp) = (&mut ws.scratch_full, &mut ws.scratch_block);
        mat.resize(n * n, 0.0);
        tmp.resize(nf * nf, 0.0);
        let warm1 = warm.map(|_| [load]);
        let result = if self.linear {
            self.coupled_matrix(blocks, comp, tab, &[], false, tmp, mat);
            wf.set_block(0, mat, None);
            wf.active_set(1, n, load, warm1.as_ref().map(|w| &w[..]))
        } else {
            // Nonlinear contact: the same secant fixed point as `exact`, one block of all.
            let mut fill = |w: &mut Workspace, x: &[f64], tangent: bool| {
                self.coupled_matrix(blocks, comp, tab, x, tangent, tmp, mat);
                w.set_block(0, mat, None);
            };
            secant_fixed_point(
                &mut wf,
                1,
                n,
                load,
                warm1.as_ref().map(|w| &w[..]),
                &mut fill,
            )
        };
        ws.x[..n].copy_from_slice(&wf.x[..n]);
        ws.delta = wf.delta;
        ws.full = Some(wf);
        result
    }

    /// The thesis' simplex on pair loads. Returns (delta, tangent stiffness, iterations).
    fn simplex(
        &self,
        blocks: &[BlockDesc],
        load: f64,
        comp: &Compiled,
        tab: &Tables,
        ws: &mut Workspace,
        warm: Option<&[f64]>,
    ) -> Result<(f64, f64, usize), String> {
        let nf = self.face_slices;
        let nb = blocks.len();
        if !self.linear {
            return Err(
                "the simplex option supports linear (fixed) contact compliance only".into(),
            );
        }
        // Per-block workspaces (single-block QPs).
        let mut single: Vec<Workspace> = (0..nb).map(|_| Workspace::new(nf)).collect();
        for (b, bd) in blocks.iter().enumerate() {
            let (c, l, u) = tab.block(bd, comp);
            single[b].set_block(0, c, Some((l, u)));
            single[b].gap[..nf].copy_from_slice(&ws.gap[b * nf..(b + 1) * nf]);
        }
        let gmin: Vec<f64> = (0..nb)
            .map(|b| {
                ws.gap[b * nf..(b + 1) * nf]
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        // Approach scale: one pair carrying the full load.
        let dscale = {
            let (_, _, u) = tab.block(&blocks[0], comp);
            load / u.iter().sum::<f64>()
        };
        let delta_of = |b: usize, fb: f64, s: &mut Vec<Workspace>| -> f64 {
            if fb <= 0.0 {
                return gmin[b];
            }
            match s[b].active_set(1, nf, fb, None) {
                Ok((d, _, _)) => d,
                Err(_) => f64::NAN,
            }
        };
        let x0: Vec<f64> = match warm {
            Some(w) if w.iter().sum::<f64>() > 0.0 => {
                let s: f64 = w.iter().sum();
                w.iter().map(|v| v * load / s).collect()
            }
            _ => vec![load / nb as f64; nb],
        };
        let obj = |x: &[f64], s: &mut Vec<Workspace>| -> f64 {
            let mut sum = 0.0;
            let mut deltas = [0.0; MAX_PAIRS];
            let mut nl = 0;
            let mut dsum = 0.0;
            let mut pen = 0.0;
            for b in 0..nb {
                let fb = x[b].max(0.0);
                sum += fb;
                deltas[b] = delta_of(b, fb, s);
                if x[b] > 0.0 {
                    nl += 1;
                    dsum += deltas[b];
                } else {
                    pen += (x[b] / load).powi(2);
                }
            }
            let dbar = if nl > 0 {
                dsum / nl as f64
            } else {
                gmin.iter().copied().fold(f64::INFINITY, f64::min)
            };
            let mut phi = ((load - sum) / load).powi(2) + pen;
            for b in 0..nb {
                if x[b] > 0.0 {
                    phi += ((deltas[b] - dbar) / dscale).powi(2);
                } else {
                    phi += ((dbar - deltas[b]).max(0.0) / dscale).powi(2);
                }
            }
            phi
        };
        let (x, iters) = if nb == 1 {
            (vec![load], 0)
        } else {
            let o = SimplexOptions {
                size: 0.1 * load,
                alpha: 1.0,
                gamma: 0.5,
                tol_f: self.simplex_tolerance,
                tol_x: 1e-12 * load,
                max_iterations: self.simplex_max_iterations,
            };
            let r = simplex::minimize(|x| obj(x, &mut single), &x0, &o);
            (r.x, r.iterations)
        };
        // Final: face loads per pair for the found pair loads; delta = mean of loaded pairs.
        let mut dsum = 0.0;
        let mut nl = 0;
        let mut kt = 0.0;
        for b in 0..nb {
            let fb = x[b].max(0.0);
            if fb > 0.0 {
                let (d, k, _) = single[b].active_set(1, nf, fb, None)?;
                dsum += d;
                nl += 1;
                kt += k;
                ws.x[b * nf..(b + 1) * nf].copy_from_slice(&single[b].x[..nf]);
            } else {
                ws.x[b * nf..(b + 1) * nf].iter_mut().for_each(|v| *v = 0.0);
            }
        }
        let delta = if nl > 0 { dsum / nl as f64 } else { f64::NAN };
        ws.delta = delta;
        Ok((delta, kt, iters))
    }
}

/// One pair in contact at a position.
#[derive(Clone, Copy, Debug, Default)]
struct BlockDesc {
    mesh: i64,
    m: usize,
    tp: usize,
    tg: usize,
    damaged: bool,
}

/// Output of one position.
#[derive(Clone, Debug)]
struct PosOut {
    n: usize,
    mesh: [i64; MAX_PAIRS],
    grid: [usize; MAX_PAIRS],
    pair_load: [f64; MAX_PAIRS],
    face: Vec<f64>,
    delta: f64,
    delta0: f64,
    k_tangent: f64,
    load: f64,
    iterations: usize,
}

/// Matrices, Cholesky factors and C^-1 1 per path position.
type BlockTables = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Per-evaluation factorised block tables (linear contact).
struct Tables {
    nf: usize,
    /// Per m: full matrix, Cholesky factor, u = C^-1 1.
    c: Vec<f64>,
    l: Vec<f64>,
    u: Vec<f64>,
    /// Damaged variants: (wheel, tooth, compliance factor, tables in the same layout).
    dmg: Vec<(Wheel, u32, f64, BlockTables)>,
    scale: [f64; 2],
    scale_global_inv: f64,
}

impl Tables {
    fn build(model: &SteModel, comp: &Compiled, scale_global: f64) -> Result<Tables, SteError> {
        let nf = model.face_slices;
        let mm = model.m_max + 1;
        let mut t = Tables {
            nf,
            c: Vec::new(),
            l: Vec::new(),
            u: Vec::new(),
            dmg: Vec::new(),
            scale: comp.scale,
            scale_global_inv: 1.0 / scale_global,
        };
        if !model.linear {
            return Ok(t);
        }
        let mk = |fp: f64, fg: f64| -> Result<BlockTables, SteError> {
            let mut c = vec![0.0; mm * nf * nf];
            let mut l = vec![0.0; mm * nf * nf];
            let mut u = vec![0.0; mm * nf];
            for m in 0..mm {
                let blk = &mut c[m * nf * nf..(m + 1) * nf * nf];
                let bp = &model.body[0][m * nf * nf..(m + 1) * nf * nf];
                let bg = &model.body[1][m * nf * nf..(m + 1) * nf * nf];
                for i in 0..nf * nf {
                    blk[i] = (fp * bp[i] + fg * bg[i]) / scale_global;
                }
                for f in 0..nf {
                    blk[f * nf + f] += (fp * model.contact[0][m] + fg * model.contact[1][m])
                        / model.face_w_m[f]
                        / scale_global;
                }
                let lb = &mut l[m * nf * nf..(m + 1) * nf * nf];
                lb.copy_from_slice(blk);
                if !chol(lb, nf) {
                    return Err(SteError::Compliance(format!(
                        "tooth-pair compliance at path position {m} is not positive definite"
                    )));
                }
                let ub = &mut u[m * nf..(m + 1) * nf];
                ub.iter_mut().for_each(|v| *v = 1.0);
                chol_solve(lb, nf, ub);
            }
            Ok((c, l, u))
        };
        let (c, l, u) = mk(comp.scale[0], comp.scale[1])?;
        t.c = c;
        t.l = l;
        t.u = u;
        for &(w, tooth, f) in &comp.damage {
            let (fp, fg) = match w {
                Wheel::Pinion => (comp.scale[0] * f, comp.scale[1]),
                Wheel::Gear => (comp.scale[0], comp.scale[1] * f),
            };
            t.dmg.push((w, tooth, f, mk(fp, fg)?));
        }
        Ok(t)
    }

    /// Wheel compliance factors for a block (damage included).
    fn factors(&self, bd: &BlockDesc, _comp: &Compiled) -> (f64, f64) {
        let (mut fp, mut fg) = (self.scale[0], self.scale[1]);
        if bd.damaged {
            for (w, tooth, f, ..) in &self.dmg {
                match w {
                    Wheel::Pinion if *tooth as usize == bd.tp => fp *= f,
                    Wheel::Gear if *tooth as usize == bd.tg => fg *= f,
                    _ => {}
                }
            }
        }
        (fp, fg)
    }

    /// (matrix, factor, u) of a block.
    fn block(&self, bd: &BlockDesc, _comp: &Compiled) -> (&[f64], &[f64], &[f64]) {
        let nf = self.nf;
        let (a, b) = (bd.m * nf * nf, (bd.m + 1) * nf * nf);
        let (ua, ub) = (bd.m * nf, (bd.m + 1) * nf);
        if bd.damaged {
            // The first damage entry hitting this pair (several damaged teeth meeting in one
            // pair is not combined).
            for (w, tooth, _, (c, l, u)) in &self.dmg {
                let hit = match w {
                    Wheel::Pinion => *tooth as usize == bd.tp,
                    Wheel::Gear => *tooth as usize == bd.tg,
                };
                if hit {
                    return (&c[a..b], &l[a..b], &u[ua..ub]);
                }
            }
        }
        (&self.c[a..b], &self.l[a..b], &self.u[ua..ub])
    }
}

/// In-place Cholesky of a row-major SPD matrix (lower factor in the lower triangle). Small
/// dense blocks in the hot loop, where a general library's call overhead dominates.
fn chol(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

/// Solve L L^T x = b in place.
fn chol_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// Nonlinear contact: fixed point on the secant contact compliance. `fill(ws, x, tangent)` sets
/// the `nblk` blocks of `bs` slices for loads `x` (secant or tangent contact compliance); the
/// active-set solve runs on them until the loads settle, then the tangent stiffness is taken
/// on the converged active set. Returns (delta, tangent stiffness, iterations); loads in ws.x.
fn secant_fixed_point(
    ws: &mut Workspace,
    nblk: usize,
    bs: usize,
    load: f64,
    warm: Option<&[f64]>,
    fill: &mut dyn FnMut(&mut Workspace, &[f64], bool),
) -> Result<(f64, f64, usize), String> {
    let n = nblk * bs;
    // Start with the loads spread evenly.
    let mut x_old = vec![load / n as f64; n];
    let mut total_it = 0;
    let mut warm_v: Option<Vec<f64>> = warm.map(|w| w.to_vec());
    for _outer in 0..60 {
        fill(ws, &x_old, false);
        let (_d, _k, it) = ws.active_set(nblk, bs, load, warm_v.as_deref())?;
        total_it += it;
        let diff = ws.x[..n]
            .iter()
            .zip(&x_old)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        x_old.copy_from_slice(&ws.x[..n]);
        warm_v = Some(
            (0..nblk)
                .map(|b| x_old[b * bs..(b + 1) * bs].iter().sum())
                .collect(),
        );
        if diff < 1e-10 * load {
            break;
        }
    }
    let delta = ws.delta;
    // Tangent contact compliance on the converged active set (set_block leaves it alone).
    fill(ws, &x_old, true);
    let kt = (0..nblk).map(|b| ws.sum_inverse_on_active(b, bs)).sum();
    Ok((delta, kt, total_it))
}

/// Active-set workspace for up to MAX_PAIRS blocks of nf points.
struct Workspace {
    nf: usize,
    /// Block matrices (copied or referenced) and full factors.
    c: Vec<f64>,
    lfull: Vec<f64>,
    ufull: Vec<f64>,
    has_full: [bool; MAX_PAIRS],
    gap: Vec<f64>,
    x: Vec<f64>,
    z: Vec<f64>,
    active: Vec<bool>,
    lsub: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    idx: Vec<usize>,
    /// Scratch vectors of the block solves.
    su: Vec<f64>,
    sv: Vec<f64>,
    delta: f64,
    /// The one-block workspace of the coupled solve (all pairs' slices), kept between calls,
    /// and the coupled assembly's scratch (full matrix, one pair block).
    full: Option<Box<Workspace>>,
    scratch_full: Vec<f64>,
    scratch_block: Vec<f64>,
}

impl Workspace {
    fn new(nf: usize) -> Self {
        let nn = MAX_PAIRS * nf;
        Workspace {
            nf,
            c: vec![0.0; MAX_PAIRS * nf * nf],
            lfull: vec![0.0; MAX_PAIRS * nf * nf],
            ufull: vec![0.0; nn],
            has_full: [false; MAX_PAIRS],
            gap: vec![0.0; nn],
            x: vec![0.0; nn],
            z: vec![0.0; nn],
            active: vec![false; nn],
            lsub: vec![0.0; nf * nf],
            u: vec![0.0; nn],
            v: vec![0.0; nn],
            idx: vec![0; nf],
            su: vec![0.0; nf],
            sv: vec![0.0; nf],
            delta: 0.0,
            full: None,
            scratch_full: Vec::new(),
            scratch_block: Vec::new(),
        }
    }

    fn set_block(&mut self, b: usize, c: &[f64], full: Option<(&[f64], &[f64])>) {
        let nf = self.nf;
        self.c[b * nf * nf..(b + 1) * nf * nf].copy_from_slice(c);
        match full {
            Some((l, u)) => {
                self.lfull[b * nf * nf..(b + 1) * nf * nf].copy_from_slice(l);
                self.ufull[b * nf..(b + 1) * nf].copy_from_slice(u);
                self.has_full[b] = true;
            }
            None => self.has_full[b] = false,
        }
    }

    /// EQP on the current active set: fills u, v (C_AA^-1 1, C_AA^-1 g_A, zero off the active
    /// set) per block; returns (sum 1.u, sum 1.v).
    fn eqp(&mut self, nb: usize, nf: usize) -> Result<(f64, f64), String> {
        let (mut su, mut sv) = (0.0, 0.0);
        for b in 0..nb {
            let o = b * nf;
            let na = (0..nf).filter(|&f| self.active[o + f]).count();
            for f in 0..nf {
                self.u[o + f] = 0.0;
                self.v[o + f] = 0.0;
            }
            if na == 0 {
                continue;
            }
            if na == nf && self.has_full[b] {
                let l = &self.lfull[b * nf * nf..(b + 1) * nf * nf];
                self.u[o..o + nf].copy_from_slice(&self.ufull[o..o + nf]);
                self.v[o..o + nf].copy_from_slice(&self.gap[o..o + nf]);
                chol_solve(l, nf, &mut self.v[o..o + nf]);
            } else {
                let mut k = 0;
                for f in 0..nf {
                    if self.active[o + f] {
                        self.idx[k] = f;
                        k += 1;
                    }
                }
                let c = &self.c[b * nf * nf..(b + 1) * nf * nf];
                for i in 0..na {
                    for j in 0..na {
                        self.lsub[i * na + j] = c[self.idx[i] * nf + self.idx[j]];
                    }
                }
                if !chol(&mut self.lsub[..na * na], na) {
                    return Err("tooth-pair compliance block is not positive definite".into());
                }
                for i in 0..na {
                    self.su[i] = 1.0;
                    self.sv[i] = self.gap[o + self.idx[i]];
                }
                chol_solve(&self.lsub[..na * na], na, &mut self.su[..na]);
                chol_solve(&self.lsub[..na * na], na, &mut self.sv[..na]);
                for i in 0..na {
                    self.u[o + self.idx[i]] = self.su[i];
                    self.v[o + self.idx[i]] = self.sv[i];
                }
            }
            for f in 0..nf {
                su += self.u[o + f];
                sv += self.v[o + f];
            }
        }
        Ok((su, sv))
    }

    /// Primal active-set solve on the blocks set with `set_block` and gaps in `gap`. Loads in
    /// `x`; returns (delta, 1^T C_AA^-1 1, iterations).
    fn active_set(
        &mut self,
        nb: usize,
        nf: usize,
        load: f64,
        warm: Option<&[f64]>,
    ) -> Result<(f64, f64, usize), String> {
        let nn = nb * nf;
        // Feasible start: warm pair loads spread uniformly over their face (scaled to sum F),
        // else all load at the smallest gap.
        self.x[..nn].iter_mut().for_each(|v| *v = 0.0);
        self.active[..nn].iter_mut().for_each(|v| *v = false);
        let mut started = false;
        if let Some(w) = warm {
            let s: f64 = w.iter().map(|v| v.max(0.0)).sum();
            if s > 0.0 {
                for (b, wb) in w.iter().enumerate().take(nb) {
                    let lb = wb.max(0.0) * load / s;
                    if lb > 0.0 {
                        for f in 0..nf {
                            self.x[b * nf + f] = lb / nf as f64;
                            self.active[b * nf + f] = true;
                        }
                    }
                }
                started = true;
            }
        }
        if !started {
            let (imin, _) =
                self.gap[..nn]
                    .iter()
                    .enumerate()
                    .fold(
                        (0, f64::INFINITY),
                        |(bi, bv), (i, &v)| if v < bv { (i, v) } else { (bi, bv) },
                    );
            self.x[imin] = load;
            self.active[imin] = true;
        }
        let max_diag = (0..nb)
            .flat_map(|b| (0..nf).map(move |f| (b, f)))
            .map(|(b, f)| self.c[b * nf * nf + f * nf + f])
            .fold(0.0, f64::max);
        let tol_r = 1e-12 * load * max_diag;
        let tol_x = 1e-14 * load;
        let max_it = 8 * nn + 40;
        for it in 1..=max_it {
            let (su, sv) = self.eqp(nb, nf)?;
            if !(su > 0.0) {
                return Err("empty active set".into());
            }
            let delta = (load + sv) / su;
            let mut alpha = f64::INFINITY;
            for i in 0..nn {
                self.z[i] = if self.active[i] {
                    delta * self.u[i] - self.v[i]
                } else {
                    0.0
                };
                if self.active[i] && self.z[i] < -tol_x {
                    let denom = self.x[i] - self.z[i];
                    let a = if denom > 0.0 { self.x[i] / denom } else { 0.0 };
                    alpha = alpha.min(a);
                }
            }
            if alpha.is_finite() {
                // Step towards z until the first load hits zero; drop zeros.
                let mut dropped = false;
                for i in 0..nn {
                    if self.active[i] {
                        self.x[i] += alpha * (self.z[i] - self.x[i]);
                        if self.x[i] <= tol_x {
                            self.x[i] = 0.0;
                            self.active[i] = false;
                            dropped = true;
                        }
                    }
                }
                if !dropped {
                    // Round-off: drop the most negative.
                    let (imin, _) = (0..nn)
                        .filter(|&i| self.active[i])
                        .map(|i| (i, self.z[i]))
                        .fold(
                            (usize::MAX, f64::INFINITY),
                            |a, b| if b.1 < a.1 { b } else { a },
                        );
                    if imin != usize::MAX {
                        self.x[imin] = 0.0;
                        self.active[imin] = false;
                    }
                }
                if !self.active[..nn].iter().any(|&a| a) {
                    return Err("active set emptied".into());
                }
                continue;
            }
            self.x[..nn].copy_from_slice(&self.z[..nn]);
            // Separation residuals of the inactive points.
            let mut worst = (usize::MAX, -tol_r);
            for b in 0..nb {
                let o = b * nf;
                let c = &self.c[b * nf * nf..(b + 1) * nf * nf];
                for p in 0..nf {
                    if self.active[o + p] {
                        continue;
                    }
                    let mut r = self.gap[o + p] - delta;
                    for q in 0..nf {
                        if self.active[o + q] {
                            r += c[p * nf + q] * self.x[o + q];
                        }
                    }
                    if r < worst.1 {
                        worst = (o + p, r);
                    }
                }
            }
            if worst.0 == usize::MAX {
                self.delta = delta;
                return Ok((delta, su, it));
            }
            self.active[worst.0] = true;
        }
        Err(format!(
            "active set did not terminate in {max_it} iterations"
        ))
    }

    /// 1^T M_AA^-1 1 for block b's current active set with the block's matrix as last set.
    fn sum_inverse_on_active(&mut self, b: usize, nf: usize) -> f64 {
        let o = b * nf;
        let m = &self.c[b * nf * nf..(b + 1) * nf * nf];
        let mut k = 0;
        for f in 0..nf {
            if self.active[o + f] {
                self.idx[k] = f;
                k += 1;
            }
        }
        if k == 0 {
            return 0.0;
        }
        for i in 0..k {
            for j in 0..k {
                self.lsub[i * k + j] = m[self.idx[i] * nf + self.idx[j]];
            }
        }
        if !chol(&mut self.lsub[..k * k], k) {
            return 0.0;
        }
        self.su[..k].iter_mut().for_each(|v| *v = 1.0);
        chol_solve(&self.lsub[..k * k], k, &mut self.su[..k]);
        self.su[..k].iter().sum()
    }
}

/// Evaluate a rig with its own effects (known errors + `[[effects]]`) plus `extra`.
pub fn run_rig(
    rig: &Rig,
    torque_nm: f64,
    extra: &[Effect],
    opts: &SteOptions,
    eval: &EvalOptions,
) -> Result<SteResult, SteError> {
    let model = SteModel::new(rig, opts)?;
    let mut eff = rig.all_effects();
    eff.extend(extra.iter().cloned());
    model.evaluate(torque_nm, &eff, eval)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_small_spd_system() {
        let mut a = vec![4.0, 2.0, 0.6, 2.0, 5.0, 1.0, 0.6, 1.0, 3.0];
        let orig = a.clone();
        assert!(chol(&mut a, 3));
        let mut b = vec![1.0, 2.0, 3.0];
        chol_solve(&a, 3, &mut b);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| orig[i * 3 + j] * b[j]).sum();
            assert!((r - (i + 1) as f64).abs() < 1e-12);
        }
    }

    #[test]
    fn active_set_matches_a_hand_solved_two_point_problem() {
        // Two uncoupled springs c1 = 1, c2 = 2 (m/N), gaps 0 and 0.5, load 1:
        // both loaded: P1 + P2 = 1, P1 = P2 * 2 + 0.5 -> P2 = 1/6, P1 = 5/6, delta = 5/6.
        let mut ws = Workspace::new(2);
        ws.set_block(0, &[1.0, 0.0, 0.0, 2.0], None);
        ws.gap[0] = 0.0;
        ws.gap[1] = 0.5;
        let (d, k, _) = ws.active_set(1, 2, 1.0, None).unwrap();
        assert!((d - 5.0 / 6.0).abs() < 1e-12 && (ws.x[0] - 5.0 / 6.0).abs() < 1e-12);
        assert!((k - 1.5).abs() < 1e-12);
        // Gap 2: the second point stays open: delta = 1, P = (1, 0).
        ws.gap[1] = 2.0;
        let (d, _, _) = ws.active_set(1, 2, 1.0, None).unwrap();
        assert!((d - 1.0).abs() < 1e-12 && ws.x[1] == 0.0);
    }
}
