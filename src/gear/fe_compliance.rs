//! Tooth compliance from finite elements (thesis ch. 3): the body matrix C_B from a 3D single
//! tooth + rim model (by default the full ring), the local contact compliance C_c from 2D plane-strain tooth
//! models, and the `tooth-compliance/1` file that carries both to the static TE solver.
//!
//! Method (details and choices in `docs/COMPLIANCE.md`):
//! - Geometry: [`super::tooth::ToothProfile`] (involute + rack-generated trochoidal fillet) from
//!   the rig's gear data; section mesh [`super::tooth::Section`] extruded along the face into
//!   CHEXA (quadrilaterals) and CPENTA (the rim's 2:1 transition triangles).
//! - Decks: plain small-field NASTRAN bulk data in **mm, N, MPa** (the FE core is unit-agnostic;
//!   eight-column reals keep 6-7 digits of a millimetre coordinate); the solved model is the
//!   parsed deck (so `gearfe run DECK` reproduces it) with the grid coordinates replaced by
//!   their unrounded values (relative change < 1e-6; it keeps the face mirror symmetry exact).
//! - BCs: inner rim arc clamped (T1-T3). The rim is by default the closed full ring (plain rim
//!   in place of the other teeth, no cut faces): a sector's cut faces stiffen the rim and the
//!   body compliance only converges as the sector closes. With a sector
//!   (`FeSpec::rim_extra_pitches`) its two radial cut faces are on rollers (no circumferential
//!   displacement, CD = a CORD2C about the gear axis), or clamped / free ([`CutFaceBc`]). Rotations are removed by GRID PS = 456 (solids carry no rotations).
//! - C_B: a unit force along the load normal (line of action) at each flank point A_j; column j
//!   holds the displacements, projected on each point's force direction, of the points B_i
//!   where the load lines meet the tooth centre plane (fig. 3.12), which leaves the Hertzian
//!   near field of the point force out (eq. 3.6). Face-width symmetry: only the loads on the
//!   first ceil(n_face / 2) face positions are solved; the others are mirror images. One
//!   symbolic + one numeric factorization; the right-hand sides are solved in parallel blocks.
//! - C_c: per profile position a 2D plane-strain **tooth pair** (this tooth's section and the
//!   mate's, the mate placed in mesh with its contact point and normal on this tooth's), both
//!   refined at the contact point (arc element size a_min/3, a_min the Hertz half-width at the
//!   lowest tabulated load), CGAP elements between opposite flank nodes across the contact
//!   zone, solved by SOL 106 (`solvers::contact2d`) under a rigid rotation of this tooth's rim
//!   (displacement control, secant steps to each tabulated line load; the mate's rim clamped).
//!   C_c = change of the distance A-B (contact point to mid-plane point, fig. 3.12) per unit
//!   line load, at the design load and as a deflection table. The earlier model (one tooth
//!   loaded by the Hertz pressure, [`contact_compliance`]) is kept for comparison.

use super::compliance::{e_star, file_gear, file_material, utc_now, HertzCtx};
use super::geometry::{PairGeometry, Wheel, WheelGeometry};
use super::rig::Material;
use super::tooth::{Section, SectionSpec, ToothProfile};
use crate::assembly::{self, Library, Pattern};
use crate::deck::write::{FieldSize, Value, Writer};
use crate::formats::compliance::{
    CompliancePoint, ContactCompliance, Provenance, ToothComplianceFile,
};
use crate::ids::{GridId, SetId};
use crate::material::Isotropic;
use crate::model::{DofMap, Model};
use crate::solvers::contact2d::{Body, ContactPair, ContactProblem, PlaneMesh};
use crate::solvers::factor::{SymbolicFactor, SymmetricFactor};
use faer::Mat;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::time::Instant;

/// Millimetres per metre (decks are in mm, N, MPa).
const MM: f64 = 1e3;

/// Boundary condition on the rim sector's radial cut faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CutFaceBc {
    /// No circumferential displacement (radial and axial free).
    #[default]
    Roller,
    /// All translations fixed.
    Clamped,
    /// Free.
    Free,
}

impl CutFaceBc {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "roller" => Some(CutFaceBc::Roller),
            "clamped" => Some(CutFaceBc::Clamped),
            "free" => Some(CutFaceBc::Free),
            _ => None,
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            CutFaceBc::Roller => "roller",
            CutFaceBc::Clamped => "clamped",
            CutFaceBc::Free => "free",
        }
    }
}

/// Mesh and point-grid controls.
#[derive(Clone, Debug, PartialEq)]
pub struct FeSpec {
    /// Profile positions (radii across the active profile, SAP .. tip end of contact).
    pub n_profile: usize,
    /// Face positions (centres of equal strips).
    pub n_face: usize,
    /// Refinement factor (1 = base mesh: 8 columns, ~14 tooth rows, 2 layers per strip).
    pub refine: usize,
    /// Rack tip radius / module.
    pub rack_tip_radius_coeff: f64,
    /// Rim depth below the root circle [m] (None: down to the bore radius of the gear data).
    pub rim_depth_m: Option<f64>,
    pub bc: CutFaceBc,
    /// Plain rim added on each side of the tooth's pitch sector, in pitches (see
    /// `SectionSpec::rim_extra_pitches`); the default `f64::INFINITY` is the closed full
    /// ring (no cut faces, so `bc` does not apply), the limit a sector approaches: a sector
    /// with roller cut faces stiffens the rim (-15 % at +-7 pi/z, docs/COMPLIANCE.md).
    pub rim_extra_pitches: f64,
    /// Unloaded neighbour teeth meshed on each side of the 3D tooth (the 2D contact models
    /// have none); they give `BodyResult::cross`, which the file carries (+-1) for the static
    /// TE solver's rim coupling. Default 1.
    pub neighbour_teeth: usize,
    /// Solve only half the face loads and mirror (exact for the symmetric mesh).
    pub use_symmetry: bool,
}

impl Default for FeSpec {
    fn default() -> Self {
        FeSpec {
            n_profile: 5,
            n_face: 7,
            refine: 1,
            rack_tip_radius_coeff: super::tooth::DEFAULT_RACK_TIP_RADIUS_COEFF,
            rim_depth_m: None,
            bc: CutFaceBc::Roller,
            rim_extra_pitches: f64::INFINITY,
            neighbour_teeth: 1,
            use_symmetry: true,
        }
    }
}

impl FeSpec {
    fn section_spec(&self, w: &WheelGeometry, keys: Vec<f64>) -> SectionSpec {
        let f = self.refine.max(1);
        SectionSpec {
            across: 8 * f,
            tooth_rows: 14 * f,
            rim_first_step_m: None,
            rim_ratio: 1.0 + 0.3 / f as f64,
            rim_extra_pitches: self.rim_extra_pitches,
            neighbour_teeth: self.neighbour_teeth,
            rim_depth_m: self.rim_depth(w),
            key_radii_m: keys,
            focus: None,
        }
    }
    /// Whether the rim of wheel `w` is the closed full ring.
    pub fn full_ring(&self, w: &WheelGeometry) -> bool {
        super::tooth::closes_ring(w.teeth, self.rim_extra_pitches)
    }
    /// The rim model in words, for deck headers.
    pub fn rim_label(&self, w: &WheelGeometry) -> String {
        let nb = if self.neighbour_teeth > 0 {
            let n = self.neighbour_teeth;
            let teeth = if n == 1 { "tooth" } else { "teeth" };
            format!(", {n} unloaded neighbour {teeth} each side")
        } else {
            String::new()
        };
        if self.full_ring(w) {
            format!("full ring (plain rim in place of the other teeth{nb}, no cut faces)")
        } else {
            let bc = match self.bc {
                CutFaceBc::Roller => {
                    "roller (CD 1 = CORD2C about z, component 2 = theta)".to_string()
                }
                other => other.as_str().to_string(),
            };
            format!(
                "sector +-{} pi/z{nb}, cut faces {bc}",
                1.0 + 2.0 * self.rim_extra_pitches,
            )
        }
    }
    /// Rim depth used for wheel `w` [m].
    pub fn rim_depth(&self, w: &WheelGeometry) -> f64 {
        self.rim_depth_m
            .unwrap_or(w.root_radius_m - w.bore_radius_m)
    }
}

/// One flank load point of the 3D model.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadPoint {
    pub id: u32,
    pub radius_m: f64,
    pub roll_angle_deg: f64,
    pub face_m: f64,
    /// Row (profile index) and strip (face index).
    pub profile: usize,
    pub strip: usize,
    /// Grid of A and unit force direction (basic, x-y plane).
    pub grid_a: u32,
    pub normal: [f64; 2],
    /// Mid-plane point B: grids and linear weights.
    pub grid_b: [(u32, f64); 2],
    pub b_y_m: f64,
}

/// The 3D tooth model: deck text plus what the post-processing needs.
#[derive(Clone, Debug)]
pub struct ToothDeck {
    pub text: String,
    /// Bulk data only (GRID, CHEXA, CPENTA), for `meshes/`.
    pub mesh_text: String,
    pub points: Vec<LoadPoint>,
    pub n_face: usize,
    pub n_profile: usize,
    pub layers_m: Vec<f64>,
    pub elements: usize,
    pub hexa: usize,
    pub penta: usize,
    pub grids: usize,
    pub section: Section,
    pub profile: ToothProfile,
    /// Exact grid coordinates in deck units (mm): the solve uses these instead of the
    /// eight-column text (7 digits), so the face mirror symmetry is exact.
    pub coords: Vec<(u32, [f64; 3])>,
}

/// Profile radii of the active flank of `wheel` in the pair (increasing) [m].
pub fn profile_radii(g: &PairGeometry, wheel: Wheel, n: usize) -> Vec<f64> {
    let n = n.max(2);
    let mut r: Vec<f64> = (0..n)
        .map(|i| {
            let s = g.s_start_m + (g.s_end_m - g.s_start_m) * i as f64 / (n - 1) as f64;
            g.radius_at(wheel, s)
        })
        .collect();
    r.sort_by(f64::total_cmp);
    r
}

fn wheel_of(g: &PairGeometry, wheel: Wheel) -> &WheelGeometry {
    match wheel {
        Wheel::Pinion => &g.pinion,
        Wheel::Gear => &g.gear,
    }
}

fn other_wheel(w: Wheel) -> Wheel {
    match w {
        Wheel::Pinion => Wheel::Gear,
        Wheel::Gear => Wheel::Pinion,
    }
}

fn roll_deg(w: &WheelGeometry, r: f64) -> f64 {
    w.roll_angle_at_radius(r).to_degrees()
}

/// Common deck header: material, coordinate system, grid writing helpers.
struct DeckBuilder {
    w: Writer,
    mesh: Writer,
}

impl DeckBuilder {
    fn both(&mut self, name: &str, v: &[Value]) {
        self.w.fields(name, v);
        self.mesh.fields(name, v);
    }
}

fn grid_values(id: u32, p: [f64; 3], cd: u32, ps: u32) -> Vec<Value> {
    vec![
        id.into(),
        Value::Blank,
        (p[0] * MM).into(),
        (p[1] * MM).into(),
        (p[2] * MM).into(),
        Value::id_or_blank(cd),
        ps.into(),
    ]
}

/// Build the 3D single-tooth deck of `wheel` of the pair.
pub fn tooth_deck(
    g: &PairGeometry,
    wheel: Wheel,
    material: &Material,
    spec: &FeSpec,
    title: &str,
) -> Result<ToothDeck, String> {
    let w = wheel_of(g, wheel);
    let prof = ToothProfile::new(w, spec.rack_tip_radius_coeff).map_err(|e| e.to_string())?;
    let radii = profile_radii(g, wheel, spec.n_profile);
    let sec = Section::build(&prof, &spec.section_spec(w, radii.clone()))?;
    let nf = spec.n_face.max(1);
    let per_strip = 2 * spec.refine.max(1);
    let nl = nf * per_strip;
    let b = w.face_width_m;
    let layers: Vec<f64> = (0..=nl).map(|k| b * k as f64 / nl as f64).collect();
    let n2 = sec.nodes.len();
    let gid = |node: usize, layer: usize| (layer * n2 + node + 1) as u32;
    let mut db = DeckBuilder {
        w: Writer::new(FieldSize::Small),
        mesh: Writer::new(FieldSize::Small),
    };
    let n_el = (sec.quads.len() + sec.tris.len()) * nl;
    let header = format!(
        "{title}\n3D single tooth + rim, generated by gearfe::gear::fe_compliance\n\
         UNITS: mm, N, MPa (tonne, s). z = {} teeth, m = {} mm, alpha = {} deg, b = {} mm,\n\
         x = {}, h_a = {} m, h_f = {} m, rack tip radius {} m; rim depth {} mm.\n\
         Tooth centre line on +y, loaded flank on x > 0, face along z (z = 0 at the face middle).\n\
         {} CHEXA + {} CPENTA = {n_el} elements, {} grids.\n\
         BCs: SPC 1 = inner rim arc T1-T3; rim {}.\n\
         Subcase k = unit normal force (1 N along the line of action, into the tooth) at load point k.",
        w.teeth,
        w.module_m * MM,
        w.normal_pressure_angle_rad.to_degrees(),
        b * MM,
        w.profile_shift_coeff,
        w.addendum_coeff,
        w.dedendum_coeff,
        spec.rack_tip_radius_coeff,
        spec.rim_depth(w) * MM,
        sec.quads.len() * nl,
        sec.tris.len() * nl,
        n2 * (nl + 1),
        spec.rim_label(w),
    );
    db.w.comment(&header);
    db.mesh.comment(&header);
    // Load points.
    let mut points = Vec::new();
    for (a, &r) in radii.iter().enumerate() {
        let node = sec
            .flank_node(r)
            .ok_or_else(|| format!("no flank row at load radius {r} m"))?;
        let n = prof.load_normal(r);
        let yb = prof.centre_point_y(r);
        let cw = sec.centre_weights(yb)?;
        for f in 0..nf {
            let layer = f * per_strip + per_strip / 2;
            points.push(LoadPoint {
                id: (a * nf + f + 1) as u32,
                radius_m: r,
                roll_angle_deg: roll_deg(w, r),
                face_m: layers[layer],
                profile: a,
                strip: f,
                grid_a: gid(node, layer),
                normal: n,
                grid_b: [
                    (gid(cw[0].0, layer), cw[0].1),
                    (gid(cw[1].0, layer), cw[1].1),
                ],
                b_y_m: yb,
            });
        }
    }
    let w_ = &mut db.w;
    w_.line("SOL 101");
    w_.line("CEND");
    w_.line(&format!("TITLE = {title}"));
    w_.line("ECHO = NONE");
    w_.line("SPC = 1");
    for p in &points {
        w_.line(&format!("SUBCASE {}", p.id));
        w_.line(&format!(
            "  LABEL = unit normal force at r = {:.4} mm, z = {:.4} mm",
            p.radius_m * MM,
            p.face_m * MM
        ));
        w_.line(&format!("  LOAD = {}", p.id));
    }
    w_.line("BEGIN BULK");
    mat1_mpa(w_, material);
    w_.fields("PSOLID", &[1u32.into(), 1u32.into()]);
    gear_centre_frame(w_);
    let is_cut = cut_mask(&sec);
    let cd_cut = if spec.bc == CutFaceBc::Roller { 1 } else { 0 };
    let mut coords = Vec::with_capacity(n2 * (nl + 1));
    for l in 0..=nl {
        // z about the face middle, (2l - n) b / 2n: exactly antisymmetric in l.
        let z = (2.0 * l as f64 - nl as f64) * b / (2.0 * nl as f64);
        for (i, p) in sec.nodes.iter().enumerate() {
            let cd = if is_cut[i] { cd_cut } else { 0 };
            db.both("GRID", &grid_values(gid(i, l), [p[0], p[1], z], cd, 456));
            coords.push((gid(i, l), [p[0] * MM, p[1] * MM, z * MM]));
        }
    }
    let mut eid = 1u32;
    let (mut nh, mut np) = (0, 0);
    for l in 0..nl {
        for q in &sec.quads {
            let mut v: Vec<Value> = vec![eid.into(), 1u32.into()];
            v.extend(q.iter().map(|&n| gid(n, l).into()));
            v.extend(q.iter().map(|&n| gid(n, l + 1).into()));
            db.both("CHEXA", &v);
            eid += 1;
            nh += 1;
        }
        for t in &sec.tris {
            let mut v: Vec<Value> = vec![eid.into(), 1u32.into()];
            v.extend(t.iter().map(|&n| gid(n, l).into()));
            v.extend(t.iter().map(|&n| gid(n, l + 1).into()));
            db.both("CPENTA", &v);
            eid += 1;
            np += 1;
        }
    }
    spc_cards(&mut db.w, &sec, spec.bc, (0..=nl).collect(), &gid, "123");
    for p in &points {
        db.w.fields(
            "FORCE",
            &[
                p.id.into(),
                p.grid_a.into(),
                Value::Blank,
                1.0.into(),
                p.normal[0].into(),
                p.normal[1].into(),
                0.0.into(),
            ],
        );
    }
    db.w.line("ENDDATA");
    Ok(ToothDeck {
        text: db.w.finish(),
        mesh_text: db.mesh.finish(),
        points,
        n_face: nf,
        n_profile: radii.len(),
        layers_m: layers,
        elements: nh + np,
        hexa: nh,
        penta: np,
        grids: n2 * (nl + 1),
        section: sec,
        profile: prof,
        coords,
    })
}

/// SPC1 set 1: inner arc (`inner_comps`), cut faces per the BC.
fn spc_cards(
    w: &mut Writer,
    sec: &Section,
    bc: CutFaceBc,
    layers: Vec<usize>,
    gid: &dyn Fn(usize, usize) -> u32,
    inner_comps: &str,
) {
    let comp = |s: &str| Value::Int(s.parse().unwrap_or(0));
    let mut inner: Vec<u32> = Vec::new();
    let mut cut: Vec<u32> = Vec::new();
    for &l in &layers {
        inner.extend(sec.inner.iter().map(|&n| gid(n, l)));
        // A cut-face node on the inner arc is clamped already.
        cut.extend(
            sec.cut
                .iter()
                .filter(|n| !sec.inner.contains(n))
                .map(|&n| gid(n, l)),
        );
    }
    let mut put = |c: &str, ids: &[u32]| {
        for ch in ids.chunks(64) {
            let mut v: Vec<Value> = vec![1u32.into(), comp(c)];
            v.extend(ch.iter().map(|&g| g.into()));
            w.fields("SPC1", &v);
        }
    };
    put(inner_comps, &inner);
    match bc {
        CutFaceBc::Roller => put("2", &cut),
        CutFaceBc::Clamped => put(inner_comps, &cut),
        CutFaceBc::Free => {}
    }
}

/// A parsed, constrained and factored model.
pub struct FeSystem {
    pub model: Model,
    pub dofs: DofMap,
    pub factor: SymmetricFactor,
    pub n_free: usize,
    pub nnz_k: usize,
    pub nnz_l: usize,
    pub assemble_s: f64,
    pub factor_s: f64,
    pub parse_s: f64,
}

impl FeSystem {
    /// Parse `text`, build, constrain with SPC set 1, assemble and factor (once).
    pub fn new(
        name: &str,
        text: &str,
        exact: Option<&[(u32, [f64; 3])]>,
    ) -> Result<FeSystem, String> {
        let t0 = Instant::now();
        let read = crate::deck::read_deck_str(name, text);
        if read.diagnostics.has_errors() {
            return Err(format!(
                "generated deck {name} does not parse:\n{}",
                read.diagnostics.render(&read.sources)
            ));
        }
        let (model, d) = crate::model::build::build_model(&read.deck);
        let model = match model {
            Some(m) if !d.has_errors() => m,
            _ => {
                return Err(format!(
                    "generated deck {name} does not build:\n{}",
                    d.render(&read.sources)
                ))
            }
        };
        let mut model = model;
        if let Some(xs) = exact {
            for (id, x) in xs {
                if let Some(&n) = model.node_of.get(&GridId(*id)) {
                    model.nodes[n.idx()].x = nalgebra::Vector3::new(x[0], x[1], x[2]);
                }
            }
        }
        let parse_s = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let lib = Library::for_model(&model);
        let touched = assembly::assemble::touched_components(&model, |e| lib.touched(&model, e));
        let (dofs, _, diags) = crate::model::constraints::dof_map(&model, Some(SetId(1)), &touched);
        if diags.iter().any(|d| d.is_error()) {
            return Err(format!("generated deck {name}: constraint errors"));
        }
        let pattern = Pattern::build(&model, &dofs);
        let k = assembly::assemble(&model, &dofs, &pattern, |e| lib.stiffness(&model, e))
            .map_err(|f| format!("generated deck {name}: {} element(s) failed", f.len()))?;
        let assemble_s = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let sym = SymbolicFactor::analyze(&pattern).map_err(|e| e.to_string())?;
        let factor = sym
            .factor(&k)
            .map_err(|e| format!("generated deck {name}: {e}"))?;
        Ok(FeSystem {
            n_free: pattern.n(),
            nnz_k: pattern.nnz(),
            nnz_l: sym.nnz_l(),
            model,
            dofs,
            factor,
            assemble_s,
            factor_s: t2.elapsed().as_secs_f64(),
            parse_s,
        })
    }

    /// Free equation of grid `id`, component `c` (0-based), if free.
    pub fn eq(&self, id: u32, c: u8) -> Option<usize> {
        let n = *self.model.node_of.get(&GridId(id))?;
        self.dofs.eq(n, c).map(|e| e.idx())
    }

    /// Solve for many sparse right-hand sides (equation, value) in parallel blocks; `tick` is
    /// called with the number of solves finished in each block. Returns u_f per RHS.
    pub fn solve_many(
        &self,
        rhs: &[Vec<(usize, f64)>],
        tick: &(dyn Fn(u64) + Sync),
    ) -> Vec<Vec<f64>> {
        let n = self.n_free;
        let threads = rayon::current_num_threads().max(1);
        let block = rhs.len().div_ceil(2 * threads).max(1);
        let parts: Vec<Vec<Vec<f64>>> = rhs
            .par_chunks(block)
            .map(|ch| {
                let mut b = Mat::<f64>::zeros(n, ch.len());
                for (j, r) in ch.iter().enumerate() {
                    for &(i, v) in r {
                        b[(i, j)] += v;
                    }
                }
                self.factor.solve_in_place(&mut b);
                tick(ch.len() as u64);
                (0..ch.len())
                    .map(|j| (0..n).map(|i| b[(i, j)]).collect())
                    .collect()
            })
            .collect();
        parts.into_iter().flatten().collect()
    }

    /// Displacement (basic x, y) of a grid whose CD is basic, from u_f.
    pub fn uxy(&self, u: &[f64], id: u32) -> [f64; 2] {
        let g = |c| self.eq(id, c).map(|e| u[e]).unwrap_or(0.0);
        [g(0), g(1)]
    }
}

/// Timings and sizes of one FE compliance run.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct FeStats {
    pub elements: usize,
    pub hexa: usize,
    pub penta: usize,
    pub grids: usize,
    pub dofs: usize,
    pub nnz_l: usize,
    pub solves: usize,
    pub build_s: f64,
    pub assemble_s: f64,
    pub factor_s: f64,
    pub solve_s: f64,
}

/// The body compliance of one tooth.
#[derive(Clone, Debug)]
pub struct BodyResult {
    pub deck: ToothDeck,
    /// Row-major n x n [m/N].
    pub c: Vec<f64>,
    /// Neighbour teeth (`FeSpec::neighbour_teeth`): (offset in pitches, row-major n x n):
    /// row i = displacement of the neighbour's point B_i along its own load normal, column
    /// j = unit load at this tooth's point j [m/N]. The coupling through the rim that
    /// independent tooth pairs (thesis eq. 3.1) leave out.
    pub cross: Vec<(i32, Vec<f64>)>,
    pub stats: FeStats,
}

impl BodyResult {
    pub fn n(&self) -> usize {
        self.deck.points.len()
    }
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.c[i * self.n() + j]
    }
    /// Body compliance per unit face width under a uniform line load at profile position a
    /// (every strip loaded with its share, face-averaged deflection) [m^2/N].
    pub fn line_load_compliance(&self, a: usize) -> f64 {
        self.line_load_of(&self.c, a, a)
    }
    /// Line-load coupling to neighbour `offset` [m^2/N]: face-averaged deflection of its
    /// profile position `a_resp` under a uniform line load at this tooth's position `a_load`
    /// (None without that neighbour).
    pub fn cross_line_load(&self, offset: i32, a_resp: usize, a_load: usize) -> Option<f64> {
        let c = &self.cross.iter().find(|(o, _)| *o == offset)?.1;
        Some(self.line_load_of(c, a_resp, a_load))
    }
    /// Every strip at profile position `a_load` loaded with its share of a unit line load,
    /// the face-averaged response at `a_resp`, of the n x n matrix `c` [m^2/N].
    fn line_load_of(&self, c: &[f64], a_resp: usize, a_load: usize) -> f64 {
        let (n, nf) = (self.n(), self.deck.n_face);
        let b = self.deck.profile.wheel.face_width_m;
        let trib = b / nf as f64;
        let mut s = 0.0;
        for fi in 0..nf {
            for fj in 0..nf {
                s += c[(a_resp * nf + fi) * n + a_load * nf + fj] * trib * (trib / b);
            }
        }
        s
    }
}

/// Solve the 3D body compliance of `wheel` (one factorization, parallel RHS blocks).
pub fn body_compliance(
    g: &PairGeometry,
    wheel: Wheel,
    material: &Material,
    spec: &FeSpec,
    title: &str,
    tick: &(dyn Fn(u64) + Sync),
) -> Result<BodyResult, String> {
    let t0 = Instant::now();
    let deck = tooth_deck(g, wheel, material, spec, title)?;
    let sys = FeSystem::new(&format!("{title}.bdf"), &deck.text, Some(&deck.coords))?;
    let build_s = t0.elapsed().as_secs_f64() - sys.assemble_s - sys.factor_s;
    let nf = deck.n_face;
    let np = deck.n_profile;
    let solved_strips: Vec<usize> = if spec.use_symmetry {
        (0..nf.div_ceil(2)).collect()
    } else {
        (0..nf).collect()
    };
    let mut rhs = Vec::new();
    let mut which = Vec::new();
    for a in 0..np {
        for &f in &solved_strips {
            let p = &deck.points[a * nf + f];
            let mut r = Vec::new();
            for c in 0..2u8 {
                if let Some(e) = sys.eq(p.grid_a, c) {
                    r.push((e, p.normal[c as usize]));
                }
            }
            rhs.push(r);
            which.push(a * nf + f);
        }
    }
    let t1 = Instant::now();
    let sols = sys.solve_many(&rhs, tick);
    let solve_s = t1.elapsed().as_secs_f64();
    let n = deck.points.len();
    let mut c = vec![0.0; n * n];
    // Response (in the force direction) of B_i for the load solved in `u`; `mirror` reads
    // the face-mirrored points.
    // Response of B_i in its force direction for the load solved in `u`; `mirror` reads the
    // face-mirrored point; `copy` = (pitch offset, node map) reads the same point on a
    // neighbour tooth (the copy of B_i, the normal rotated with the copy).
    let n2 = deck.section.nodes.len() as u32;
    let half_pitch = PI / deck.profile.wheel.teeth as f64;
    let resp = |u: &[f64], i: usize, mirror: bool, copy: Option<(i32, &[usize])>| -> f64 {
        let pi = &deck.points[i];
        let ii = if mirror {
            pi.profile * nf + (nf - 1 - pi.strip)
        } else {
            i
        };
        let d = copy.map_or(0.0, |(off, _)| off as f64 * 2.0 * half_pitch);
        let nrm = [
            pi.normal[0] * d.cos() + pi.normal[1] * d.sin(),
            pi.normal[1] * d.cos() - pi.normal[0] * d.sin(),
        ];
        let mut s = 0.0;
        for &(gb, wt) in &deck.points[ii].grid_b {
            let g = match copy {
                Some((_, map)) => {
                    let (layer, node) = ((gb - 1) / n2, (gb - 1) % n2);
                    layer * n2 + map[node as usize] as u32 + 1
                }
                None => gb,
            };
            let v = sys.uxy(u, g);
            s += wt * (v[0] * nrm[0] + v[1] * nrm[1]);
        }
        s / MM // mm/N -> m/N
    };
    let mut cross: Vec<(i32, Vec<f64>)> = deck
        .section
        .neighbours
        .iter()
        .map(|(o, _)| (*o, vec![0.0; n * n]))
        .collect();
    for (k, &j) in which.iter().enumerate() {
        let u = &sols[k];
        let pj = &deck.points[j];
        let jm = pj.profile * nf + (nf - 1 - pj.strip);
        let mirrored = spec.use_symmetry && jm != j;
        let copies = std::iter::once((None, &mut c)).chain(
            deck.section
                .neighbours
                .iter()
                .zip(cross.iter_mut())
                .map(|((off, map), (_, cx))| (Some((*off, map.as_slice())), cx)),
        );
        for (copy, out) in copies {
            for i in 0..n {
                out[i * n + j] = resp(u, i, false, copy);
                if mirrored {
                    out[i * n + jm] = resp(u, i, true, copy);
                }
            }
        }
    }
    let stats = FeStats {
        elements: deck.elements,
        hexa: deck.hexa,
        penta: deck.penta,
        grids: deck.grids,
        dofs: sys.n_free,
        nnz_l: sys.nnz_l,
        solves: rhs.len(),
        build_s: build_s.max(0.0),
        assemble_s: sys.assemble_s,
        factor_s: sys.factor_s,
        solve_s,
    };
    Ok(BodyResult {
        deck,
        c,
        cross,
        stats,
    })
}

// ------------------------------------------------------------------------------------------
// 2D contact (local) compliance
// ------------------------------------------------------------------------------------------

/// Contact compliance of one tooth along its profile.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactResult {
    /// Contact radii (increasing) [m].
    pub radii_m: Vec<f64>,
    pub roll_angle_deg: Vec<f64>,
    /// Design line load [N/m].
    pub line_load_n_per_m: f64,
    /// Secant compliance at the design load (approach A-B / line load) [m^2/N].
    pub compliance_m2_per_n: Vec<f64>,
    /// Hertz half-width at the design load [m].
    pub half_width_m: Vec<f64>,
    /// Line loads of the deflection table [N/m] and approach rows per radius [m].
    pub line_loads_n_per_m: Vec<f64>,
    pub deflection_m: Vec<Vec<f64>>,
    /// Distance A-B [m] per radius.
    pub h_centre_m: Vec<f64>,
    pub stats: FeStats,
    /// The deck of the first position (for `decks/`).
    pub sample_deck: String,
    pub method: String,
    /// Gap solves only: contact half-width from the gap forces at the design load [m], the
    /// mate's A-B compliance in the same solve [m^2/N], the arc element size at A [m].
    pub fe_half_width_m: Vec<f64>,
    pub mate_compliance_m2_per_n: Vec<f64>,
    pub element_size_m: Vec<f64>,
}

/// One contact position: approaches per load [m], half-width [m], A-B distance [m], stats,
/// deck text.
type PositionOut = (Vec<f64>, f64, f64, FeStats, String);

/// Load factors of the deflection table (x design line load).
pub const CONTACT_LOAD_FACTORS: [f64; 7] = [0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0];

/// Consistent nodal forces of the Hertz pressure p0 sqrt(1 - t^2/a^2) (total `w` per unit
/// thickness) on the flank polyline `pts` (arc positions `t` relative to A) [same units].
pub fn hertz_nodal(t: &[f64], a: f64, w: f64) -> Vec<f64> {
    let p0 = 2.0 * w / (PI * a);
    let mut f = vec![0.0; t.len()];
    for k in 0..t.len().saturating_sub(1) {
        let (t0, t1) = (t[k], t[k + 1]);
        if t1 <= -a || t0 >= a {
            continue;
        }
        let m = 64;
        for q in 0..m {
            let s = (q as f64 + 0.5) / m as f64;
            let x = t0 + (t1 - t0) * s;
            let p = if x.abs() < a {
                p0 * (1.0 - (x / a).powi(2)).sqrt()
            } else {
                0.0
            };
            let dl = (t1 - t0) / m as f64;
            f[k] += p * (1.0 - s) * dl;
            f[k + 1] += p * s * dl;
        }
    }
    // Exact total (the quadrature of the square-root edge is slightly off).
    let tot: f64 = f.iter().sum();
    if tot > 0.0 {
        f.iter_mut().for_each(|v| *v *= w / tot);
    }
    f
}

/// 2D plane-strain deck of the tooth of `wheel` refined at radius `rc` with element size `e`,
/// loaded by the Hertz pressure of half-widths `a_l` for line loads `w_l` (one subcase each).
#[allow(clippy::too_many_arguments)]
fn contact_deck(
    prof: &ToothProfile,
    spec: &FeSpec,
    rc: f64,
    e: f64,
    loads: &[(f64, f64)],
    material: &Material,
    title: &str,
) -> Result<ContactDeck, String> {
    let w = &prof.wheel;
    let f = spec.refine.max(1);
    let sspec = SectionSpec {
        across: 8 * f,
        tooth_rows: 14 * f,
        rim_first_step_m: None,
        rim_ratio: 1.0 + 0.4 / f as f64,
        rim_extra_pitches: spec.rim_extra_pitches,
        neighbour_teeth: 0,
        rim_depth_m: spec.rim_depth(w),
        key_radii_m: vec![rc],
        focus: Some((rc, e)),
    };
    let sec = Section::build(prof, &sspec)?;
    let gid = |n: usize, _l: usize| (n + 1) as u32;
    let mut wr = Writer::new(FieldSize::Small);
    wr.comment(&format!(
        "{title}\n2D plane-strain tooth section (CPLSTN4/CPLSTN3, thickness 1 mm), refined at the contact point\n\
         r = {:.4} mm (element size {:.5} mm); Hertz pressure loads, one subcase per line load.\n\
         UNITS: mm, N, MPa. BCs as the 3D model: inner arc T1-T2 clamped, rim {}.",
        rc * MM,
        e * MM,
        FeSpec {
            neighbour_teeth: 0,
            ..spec.clone()
        }
        .rim_label(w)
    ));
    wr.line("SOL 101");
    wr.line("CEND");
    wr.line(&format!("TITLE = {title}"));
    wr.line("ECHO = NONE");
    wr.line("SPC = 1");
    for (k, (wl, _)) in loads.iter().enumerate() {
        wr.line(&format!("SUBCASE {}", k + 1));
        wr.line(&format!("  LABEL = Hertz line load {:.1} N/mm", wl / MM));
        wr.line(&format!("  LOAD = {}", k + 1));
    }
    wr.line("BEGIN BULK");
    mat1_mpa(&mut wr, material);
    wr.fields("PPLANE", &[1u32.into(), 1u32.into(), 1.0.into()]);
    gear_centre_frame(&mut wr);
    let is_cut = cut_mask(&sec);
    for (i, p) in sec.nodes.iter().enumerate() {
        let cd = if is_cut[i] && spec.bc == CutFaceBc::Roller {
            1
        } else {
            0
        };
        wr.fields("GRID", &grid_values(gid(i, 0), [p[0], p[1], 0.0], cd, 3456));
    }
    let mut eid = 1u32;
    for q in &sec.quads {
        let mut v: Vec<Value> = vec![eid.into(), 1u32.into()];
        v.extend(q.iter().map(|&n| gid(n, 0).into()));
        wr.fields("CPLSTN4", &v);
        eid += 1;
    }
    for t in &sec.tris {
        let mut v: Vec<Value> = vec![eid.into(), 1u32.into()];
        v.extend(t.iter().map(|&n| gid(n, 0).into()));
        wr.fields("CPLSTN3", &v);
        eid += 1;
    }
    spc_cards(&mut wr, &sec, spec.bc, vec![0], &gid, "12");
    // Flank polyline and arc positions relative to A.
    let fl: Vec<[f64; 2]> = sec.flank.iter().map(|&(_, n)| sec.nodes[n]).collect();
    let ia = sec
        .flank
        .iter()
        .position(|(r, _)| (r - rc).abs() < 1e-9 * rc)
        .ok_or("contact row missing")?;
    let mut t = vec![0.0; fl.len()];
    for k in 1..fl.len() {
        let d = ((fl[k][0] - fl[k - 1][0]).powi(2) + (fl[k][1] - fl[k - 1][1]).powi(2)).sqrt();
        t[k] = t[k - 1] + d;
    }
    let ta = t[ia];
    t.iter_mut().for_each(|v| *v -= ta);
    let n = prof.load_normal(rc);
    let mut forces = Vec::new();
    for (k, &(wl, a)) in loads.iter().enumerate() {
        // Per 1 mm thickness: w [N/m] -> N/mm; lengths in mm.
        let tm: Vec<f64> = t.iter().map(|v| v * MM).collect();
        let fnod = hertz_nodal(&tm, a * MM, wl / MM);
        let mut list = Vec::new();
        for (j, &fv) in fnod.iter().enumerate() {
            if fv > 0.0 {
                let g = gid(sec.flank[j].1, 0);
                wr.fields(
                    "FORCE",
                    &[
                        ((k + 1) as u32).into(),
                        g.into(),
                        Value::Blank,
                        fv.into(),
                        n[0].into(),
                        n[1].into(),
                        0.0.into(),
                    ],
                );
                list.push((g, [fv * n[0], fv * n[1]]));
            }
        }
        forces.push(list);
    }
    wr.line("ENDDATA");
    let ga = gid(sec.flank[ia].1, 0);
    let cw = sec.centre_weights(prof.centre_point_y(rc))?;
    let gb = [(gid(cw[0].0, 0), cw[0].1), (gid(cw[1].0, 0), cw[1].1)];
    Ok(ContactDeck {
        text: wr.finish(),
        section: sec,
        forces,
        grid_a: ga,
        grid_b: gb,
    })
}

/// A 2D contact deck and its post-processing data.
struct ContactDeck {
    text: String,
    section: Section,
    /// Per subcase: (grid, force x-y [N]).
    forces: Vec<Vec<(u32, [f64; 2])>>,
    grid_a: u32,
    grid_b: [(u32, f64); 2],
}

/// Contact compliance of `wheel` at `n` profile positions of the pair at the design line load
/// `w_design` [N/m] loaded by the Hertz pressure (the earlier approach; kept for comparison
/// with the gap-contact source [`contact_compliance_gap`]).
#[allow(clippy::too_many_arguments)]
pub fn contact_compliance(
    g: &PairGeometry,
    wheel: Wheel,
    material: &Material,
    mate: &Material,
    spec: &FeSpec,
    n: usize,
    w_design: f64,
    title: &str,
    tick: &(dyn Fn(u64) + Sync),
) -> Result<ContactResult, String> {
    let w = wheel_of(g, wheel);
    let prof = ToothProfile::new(w, spec.rack_tip_radius_coeff).map_err(|e| e.to_string())?;
    let es = e_star(material, mate);
    // Contact positions: the profile positions, the tip one moved inward so the Hertz zone at
    // twice the design load stays on the flank (1.5 a from the tip edge; dR = dt r_b / R).
    let radii: Vec<f64> = profile_radii(g, wheel, n)
        .into_iter()
        .map(|r| {
            let s = g.s_at_radius(wheel, r);
            let hz = HertzCtx {
                rho_self_m: g.curvature_radius_at(wheel, s).max(1e-6),
                rho_mate_m: g.curvature_radius_at(other_wheel(wheel), s).max(1e-6),
                e_star_pa: es,
            };
            // Same positions as the gap solves (both tips respected).
            contact_radius_inside_tips(g, wheel, r, hz.half_width(2.0 * w_design))
        })
        .collect();
    let mut stats = FeStats::default();
    let mut out = ContactResult {
        radii_m: radii.clone(),
        roll_angle_deg: radii.iter().map(|&r| roll_deg(w, r)).collect(),
        line_load_n_per_m: w_design,
        compliance_m2_per_n: Vec::new(),
        half_width_m: Vec::new(),
        line_loads_n_per_m: CONTACT_LOAD_FACTORS.iter().map(|f| f * w_design).collect(),
        deflection_m: Vec::new(),
        h_centre_m: Vec::new(),
        stats: FeStats::default(),
        sample_deck: String::new(),
        method: "fe-hertz-pressure-2d".into(),
        fe_half_width_m: Vec::new(),
        mate_compliance_m2_per_n: Vec::new(),
        element_size_m: Vec::new(),
    };
    let results: Vec<Result<PositionOut, String>> = radii
        .par_iter()
        .enumerate()
        .map(|(k, &rc)| {
            let s = g.s_at_radius(wheel, rc);
            let hz = HertzCtx {
                rho_self_m: g.curvature_radius_at(wheel, s).max(1e-6),
                rho_mate_m: g.curvature_radius_at(other_wheel(wheel), s).max(1e-6),
                e_star_pa: es,
            };
            let loads: Vec<(f64, f64)> = out
                .line_loads_n_per_m
                .iter()
                .map(|&wl| (wl, hz.half_width(wl)))
                .collect();
            let a_min = loads.iter().map(|l| l.1).fold(f64::INFINITY, f64::min);
            let e = a_min / (3.0 * spec.refine.max(1) as f64);
            let t0 = Instant::now();
            let name = format!("{title}-contact-{}", k + 1);
            let ContactDeck {
                text,
                section: sec,
                forces,
                grid_a: ga,
                grid_b: gb,
            } = contact_deck(&prof, spec, rc, e, &loads, material, &name)?;
            let sys = FeSystem::new(&format!("{name}.bdf"), &text, None)?;
            let rhs: Vec<Vec<(usize, f64)>> = forces
                .iter()
                .map(|list| {
                    let mut r = Vec::new();
                    for &(gid, f) in list {
                        for c in 0..2u8 {
                            if let Some(e) = sys.eq(gid, c) {
                                r.push((e, f[c as usize]));
                            }
                        }
                    }
                    r
                })
                .collect();
            let t1 = Instant::now();
            let sols = sys.solve_many(&rhs, &|_| {});
            let solve_s = t1.elapsed().as_secs_f64();
            let n_ = prof.load_normal(rc);
            let defl: Vec<f64> = sols
                .iter()
                .map(|u| {
                    let ua = sys.uxy(u, ga);
                    let mut ub = [0.0; 2];
                    for &(gg, wt) in &gb {
                        let v = sys.uxy(u, gg);
                        ub[0] += wt * v[0];
                        ub[1] += wt * v[1];
                    }
                    ((ua[0] - ub[0]) * n_[0] + (ua[1] - ub[1]) * n_[1]) / MM
                })
                .collect();
            tick(1);
            let st = FeStats {
                elements: sec.quads.len() + sec.tris.len(),
                hexa: 0,
                penta: 0,
                grids: sec.nodes.len(),
                dofs: sys.n_free,
                nnz_l: sys.nnz_l,
                solves: rhs.len(),
                build_s: t0.elapsed().as_secs_f64() - sys.assemble_s - sys.factor_s - solve_s,
                assemble_s: sys.assemble_s,
                factor_s: sys.factor_s,
                solve_s,
            };
            let a_design = hz.half_width(w_design);
            Ok((defl, a_design, prof.centre_distance(rc), st, text))
        })
        .collect();
    for (k, r) in results.into_iter().enumerate() {
        let (defl, a, h, st, text) = r?;
        let i_design = CONTACT_LOAD_FACTORS
            .iter()
            .position(|f| (*f - 1.0).abs() < 1e-12)
            .unwrap_or(0);
        out.compliance_m2_per_n.push(defl[i_design] / w_design);
        out.deflection_m.push(defl);
        out.half_width_m.push(a);
        out.h_centre_m.push(h);
        stats.elements += st.elements;
        stats.grids += st.grids;
        stats.dofs += st.dofs;
        stats.nnz_l += st.nnz_l;
        stats.solves += st.solves;
        stats.build_s += st.build_s;
        stats.assemble_s += st.assemble_s;
        stats.factor_s += st.factor_s;
        stats.solve_s += st.solve_s;
        if k == radii.len() / 2 {
            out.sample_deck = text;
        }
    }
    out.stats = stats;
    Ok(out)
}

// ------------------------------------------------------------------------------------------
// 2D tooth-pair gap contact (the C_c source)
// ------------------------------------------------------------------------------------------

/// Controls of the 2D tooth-pair contact models.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairContactSpec {
    /// Arc-length element size at the contact point as a fraction of the Hertz half-width at
    /// the lowest tabulated load (divided by `refine`); `None`: Coy & Chao's size at the
    /// design load, e = b (1.2 - 0.2 c/e) with b the Hertz semi-width and c/e = 1 (e = a;
    /// the reading of b as in `contact2d::coy_chao_element_size`).
    pub size_over_a_min: Option<f64>,
    /// Gap pairs cover the flank within this multiple of the largest half-width.
    pub zone_over_a_max: f64,
    /// Relative tolerance on the contact force of each displacement-controlled solve.
    pub load_tol: f64,
}

impl Default for PairContactSpec {
    fn default() -> Self {
        PairContactSpec {
            size_over_a_min: Some(1.0 / 3.0),
            zone_over_a_max: 1.6,
            load_tol: 2e-3,
        }
    }
}

/// A tooth-pair contact problem at one contact position and where its quantities live.
#[derive(Clone, Debug)]
pub struct PairContact {
    /// Body 0 = the tooth of `wheel` (its own frame: centre at the origin), body 1 = the mate's
    /// tooth placed in mesh. Units mm, N, MPa; thickness 1 mm (forces per mm of face).
    pub problem: ContactProblem,
    /// Enforced rigid rotation of body 0's supports per radian (node, component, value).
    pub drive: Vec<(usize, u8, f64)>,
    /// Contact point A on each body (node), mid-plane point B (nodes, weights), load normal
    /// into each tooth.
    pub a_node: [usize; 2],
    pub b_nodes: [[(usize, f64); 2]; 2],
    pub normal_in: [[f64; 2]; 2],
    /// Arc position of each gap pair along body 0's flank relative to A [mm].
    pub pair_t_mm: Vec<f64>,
    /// Contact radius on each wheel [m], element size at A (arc) [m].
    pub radius_m: [f64; 2],
    pub element_m: f64,
    /// Distance A-B on each tooth [m].
    pub h_centre_m: [f64; 2],
}

/// Involute arc length from the base circle to radius R: (R^2 - r_b^2) / (2 r_b).
fn involute_arc(rb: f64, r: f64) -> f64 {
    (r * r - rb * rb).max(0.0) / (2.0 * rb)
}

fn rot2(p: [f64; 2], c: f64, s: f64) -> [f64; 2] {
    [c * p[0] - s * p[1], s * p[0] + c * p[1]]
}

/// The tooth of `wheel` against its mate at contact radius `rc` (of `wheel`): both 2D
/// plane-strain sections (the 3D model's sections, refined at the contact with arc step
/// `e_arc` [m]), the mate placed in mesh (its contact point and normal on this tooth's), gap
/// elements between opposite flank nodes within `zone` [m] of the contact point, body 1's rim
/// (inner arc and cut faces) clamped, body 0's rim driven by a rigid rotation about its centre.
#[allow(clippy::too_many_arguments)]
pub fn pair_contact(
    g: &PairGeometry,
    wheel: Wheel,
    material: &Material,
    mate: &Material,
    spec: &FeSpec,
    rc: f64,
    e_arc: f64,
    zone: f64,
) -> Result<PairContact, String> {
    let other = other_wheel(wheel);
    let (w1, w2) = (wheel_of(g, wheel), wheel_of(g, other));
    let p1 = ToothProfile::new(w1, spec.rack_tip_radius_coeff).map_err(|e| e.to_string())?;
    let p2 = ToothProfile::new(w2, spec.rack_tip_radius_coeff).map_err(|e| e.to_string())?;
    let s = g.s_at_radius(wheel, rc);
    let r2 = g.radius_at(other, s);
    let (rb1, rb2) = (w1.base_radius_m, w2.base_radius_m);
    let f = spec.refine.max(1);
    let sect = |w: &WheelGeometry, keys: Vec<f64>, focus: (f64, f64)| SectionSpec {
        across: 8 * f,
        tooth_rows: 14 * f,
        rim_first_step_m: None,
        rim_ratio: 1.0 + 0.4 / f as f64,
        rim_extra_pitches: spec.rim_extra_pitches,
        neighbour_teeth: 0,
        rim_depth_m: spec.rim_depth(w),
        key_radii_m: keys,
        focus: Some(focus),
    };
    // Radial steps giving the arc step e_arc at the contact: dt/dR = R / rho.
    let rho1 = (rc * rc - rb1 * rb1).max(0.0).sqrt().max(1e-6);
    let rho2 = (r2 * r2 - rb2 * rb2).max(0.0).sqrt().max(1e-6);
    let s1 = Section::build(&p1, &sect(w1, vec![rc], (rc, e_arc * rho1 / rc)))?;
    // Body 0 flank nodes in the zone and the mate radii at the mirrored arc positions (the
    // mate's profile runs the other way along the common tangent).
    let (arc1, arc2) = (involute_arc(rb1, rc), involute_arc(rb2, r2));
    let mut cand: Vec<(usize, f64, f64)> = Vec::new(); // (body 0 node, t [m], mate radius)
    for &(rr, n) in &s1.flank {
        if rr < p1.form_radius_m {
            continue;
        }
        let t = involute_arc(rb1, rr) - arc1;
        if t.abs() > zone {
            continue;
        }
        let a2 = arc2 - t;
        let rm = (rb2 * rb2 + 2.0 * rb2 * a2).max(0.0).sqrt();
        if rm >= p2.form_radius_m && rm <= w2.tip_radius_m * (1.0 - 1e-12) {
            cand.push((n, t, rm));
        }
    }
    let keys2: Vec<f64> = std::iter::once(r2)
        .chain(cand.iter().map(|c| c.2))
        .collect();
    let s2 = Section::build(&p2, &sect(w2, keys2, (r2, e_arc * rho2 / r2)))?;
    // Place the mate: its contact point on ours, its load normal opposite ours.
    let (pa1, n1) = (p1.flank_point(rc), p1.load_normal(rc));
    let (pa2, n2) = (p2.flank_point(r2), p2.load_normal(r2));
    let ang = (-n1[1]).atan2(-n1[0]) - n2[1].atan2(n2[0]);
    let (sn, cs) = ang.sin_cos();
    let place = |p: [f64; 2]| {
        let q = rot2([p[0] - pa2[0], p[1] - pa2[1]], cs, sn);
        [q[0] + pa1[0], q[1] + pa1[1]]
    };
    let nodes2: Vec<[f64; 2]> = s2.nodes.iter().map(|&p| place(p)).collect();
    let mut pairs = Vec::new();
    let mut pair_t_mm = Vec::new();
    for &(na, t, rm) in &cand {
        let Some(nb) = s2.flank_node(rm) else {
            continue;
        };
        let nl1 = p1.load_normal(s1.flank.iter().find(|x| x.1 == na).map_or(rc, |x| x.0));
        let nl2 = rot2(p2.load_normal(rm), cs, sn);
        let mut nn = [nl2[0] - nl1[0], nl2[1] - nl1[1]];
        let l = (nn[0] * nn[0] + nn[1] * nn[1]).sqrt();
        nn = [nn[0] / l, nn[1] / l];
        let (pa, pb) = (s1.nodes[na], nodes2[nb]);
        let u0 = ((pb[0] - pa[0]) * nn[0] + (pb[1] - pa[1]) * nn[1]).max(0.0) * MM;
        pairs.push(ContactPair {
            a: na,
            b: nb,
            normal: nn,
            u0,
        });
        pair_t_mm.push(t * MM);
    }
    let ia = s1.flank_node(rc).ok_or("contact row missing (body 0)")?;
    let ib = s2.flank_node(r2).ok_or("contact row missing (mate)")?;
    if !pairs.iter().any(|p| p.a == ia && p.b == ib) {
        return Err("no gap pair at the contact point".into());
    }
    let mesh = |nodes: &[[f64; 2]], sec: &Section| PlaneMesh {
        nodes: nodes.iter().map(|p| [p[0] * MM, p[1] * MM]).collect(),
        elements: sec
            .quads
            .iter()
            .map(|q| q.to_vec())
            .chain(sec.tris.iter().map(|t| t.to_vec()))
            .collect(),
    };
    let supports = |sec: &Section| {
        let mut v: Vec<usize> = sec.inner.iter().chain(&sec.cut).copied().collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let mut drive = Vec::new();
    for n in supports(&s1) {
        let p = s1.nodes[n];
        drive.push((n, 0u8, -p[1] * MM));
        drive.push((n, 1u8, p[0] * MM));
    }
    // Closing sense: A moves along the pair normal (-n1) for a positive drive.
    let rate = -pa1[1] * (-n1[0]) + pa1[0] * (-n1[1]);
    if rate < 0.0 {
        drive.iter_mut().for_each(|d| d.2 = -d.2);
    }
    let fixed1: Vec<(usize, u8, f64)> = supports(&s2)
        .into_iter()
        .flat_map(|n| [(n, 0u8, 0.0), (n, 1u8, 0.0)])
        .collect();
    let iso = |m: &Material| Isotropic::new(m.youngs_modulus_pa * 1e-6, m.poisson_ratio, 0.0);
    let mut problem = ContactProblem::new(
        [
            Body {
                mesh: mesh(&s1.nodes, &s1),
                material: iso(material),
                fixed: drive.clone(),
                loads: Vec::new(),
            },
            Body {
                mesh: mesh(&nodes2, &s2),
                material: iso(mate),
                fixed: fixed1,
                loads: Vec::new(),
            },
        ],
        1.0,
        pairs,
    );
    problem.ninc = 1;
    let cw1 = s1.centre_weights(p1.centre_point_y(rc))?;
    let cw2 = s2.centre_weights(p2.centre_point_y(r2))?;
    Ok(PairContact {
        problem,
        drive,
        a_node: [ia, ib],
        b_nodes: [cw1, cw2],
        normal_in: [n1, rot2(n2, cs, sn)],
        pair_t_mm,
        radius_m: [rc, r2],
        element_m: e_arc,
        h_centre_m: [p1.centre_distance(rc), p2.centre_distance(r2)],
    })
}

/// One solved state of a [`PairContact`].
#[derive(Clone, Debug)]
pub struct PairState {
    /// Drive rotation [rad], line load [N/m], approach A-B of each tooth [m].
    pub phi: f64,
    pub line_load_n_per_m: f64,
    pub approach_m: [f64; 2],
    /// Contact half-width from the gap forces [m].
    pub half_width_m: f64,
    pub closed: usize,
    pub factorizations: usize,
    pub equations: usize,
}

impl PairContact {
    /// The problem with the drive rotation `phi` [rad].
    pub fn at(&self, phi: f64) -> ContactProblem {
        let mut p = self.problem.clone();
        p.bodies[0].fixed = self
            .drive
            .iter()
            .map(|&(n, c, v)| (n, c, v * phi))
            .collect();
        p
    }
    /// Solve at drive rotation `phi`.
    pub fn solve(&self, phi: f64) -> Result<PairState, String> {
        let mut p = self.at(phi);
        let sol = match p.solve() {
            Ok(s) => s,
            Err(_) => {
                p.ninc = 4;
                p.solve().map_err(|d| {
                    d.iter()
                        .map(|x| x.message.clone())
                        .collect::<Vec<_>>()
                        .join("; ")
                })?
            }
        };
        let f: Vec<f64> = sol.pairs.iter().map(|g| g.axial_force.max(0.0)).collect();
        let w = f.iter().sum::<f64>() * MM; // N per mm of face -> N/m
        let approach = |k: usize| {
            let ua = sol.u[k][self.a_node[k]];
            let mut ub = [0.0; 2];
            for &(n, wt) in &self.b_nodes[k] {
                ub[0] += wt * sol.u[k][n][0];
                ub[1] += wt * sol.u[k][n][1];
            }
            let nn = self.normal_in[k];
            ((ua[0] - ub[0]) * nn[0] + (ua[1] - ub[1]) * nn[1]) / MM
        };
        // Half-width from the second moment of the gap forces about A: for the Hertz
        // pressure p0 sqrt(1 - t^2/a^2), int p t^2 / int p = a^2 / 4 (nodal lumping errors are
        // of second order in the spacing).
        let fsum: f64 = f.iter().sum();
        let m2: f64 = f.iter().zip(&self.pair_t_mm).map(|(f, t)| f * t * t).sum();
        let half_width_m = if fsum > 0.0 {
            2.0 * (m2 / fsum).sqrt() / MM
        } else {
            0.0
        };
        let fmax = f.iter().copied().fold(0.0, f64::max);
        Ok(PairState {
            phi,
            line_load_n_per_m: w,
            approach_m: [approach(0), approach(1)],
            half_width_m,
            closed: f.iter().filter(|&&v| v > 1e-6 * fmax).count(),
            factorizations: sol.factorizations,
            equations: sol.equations,
        })
    }

    /// Displacement-controlled solves until the contact force is within `tol` of each of
    /// `targets` [N/m] (ascending); secant steps on log w vs log phi. Returns the states
    /// (one per target) and the number of solves.
    pub fn solve_loads(
        &self,
        targets: &[f64],
        phi_guess: f64,
        tol: f64,
    ) -> Result<(Vec<PairState>, usize), String> {
        let mut hist: Vec<PairState> = Vec::new();
        let mut out = Vec::new();
        let mut solves = 0;
        for &wt in targets {
            let mut done = None;
            for _ in 0..8 {
                let phi = predict_phi(&hist, wt, phi_guess);
                let st = self.solve(phi)?;
                solves += 1;
                let ok = (st.line_load_n_per_m / wt - 1.0).abs() < tol;
                let bad = st.line_load_n_per_m.is_nan() || st.line_load_n_per_m <= 0.0;
                hist.push(st.clone());
                if ok {
                    done = Some(st);
                    break;
                }
                if bad && hist.len() > 4 {
                    break;
                }
            }
            out.push(done.ok_or_else(|| {
                format!(
                    "contact force did not reach {:.1} N/mm at r = {:.3} mm",
                    wt / MM,
                    self.radius_m[0] * MM
                )
            })?);
        }
        Ok((out, solves))
    }
}

/// Next drive angle for target load `wt` from the solved states: power-law secant through
/// the two states nearest in log w (one state: w ~ phi^1.2; none: the guess scaled linearly).
fn predict_phi(hist: &[PairState], wt: f64, phi_guess: f64) -> f64 {
    let good: Vec<&PairState> = hist.iter().filter(|s| s.line_load_n_per_m > 0.0).collect();
    match good.len() {
        0 => {
            if hist.is_empty() {
                phi_guess
            } else {
                hist.iter().map(|s| s.phi).fold(0.0, f64::max) * 2.0
            }
        }
        1 => good[0].phi * (wt / good[0].line_load_n_per_m).powf(1.0 / 1.2),
        _ => {
            let mut v = good.clone();
            v.sort_by(|a, b| {
                (a.line_load_n_per_m / wt)
                    .ln()
                    .abs()
                    .total_cmp(&(b.line_load_n_per_m / wt).ln().abs())
            });
            let (a, b) = (v[0], v[1]);
            let q = (b.line_load_n_per_m / a.line_load_n_per_m).ln() / (b.phi / a.phi).ln();
            let q = if q.is_finite() && q > 0.5 && q < 3.0 {
                q
            } else {
                1.1
            };
            a.phi * (wt / a.line_load_n_per_m).powf(1.0 / q)
        }
    }
}

/// Clamp contact radius `r` of `wheel` so the largest contact zone (half-width `a_max`)
/// stays 1.5 a_max inside both tips (the wheel's and the mate's) [m].
fn contact_radius_inside_tips(g: &PairGeometry, wheel: Wheel, r: f64, a_max: f64) -> f64 {
    let other = other_wheel(wheel);
    let lim = |w: &WheelGeometry| w.tip_radius_m - 1.5 * a_max * w.base_radius_m / w.tip_radius_m;
    let s_self = g.s_at_radius(wheel, lim(wheel_of(g, wheel)));
    let s_mate = g.s_at_radius(other, lim(wheel_of(g, other)));
    let (lo, hi) = (s_self.min(s_mate), s_self.max(s_mate));
    let s = g.s_at_radius(wheel, r).clamp(lo, hi);
    g.radius_at(wheel, s)
}

/// Contact compliance of `wheel` at `n` profile positions from 2D tooth-pair gap-contact
/// solves (SOL 106) at the tabulated line loads around `w_design` [N/m]: C_c = change of the
/// distance A-B of this tooth per unit line load (fig. 3.12).
#[allow(clippy::too_many_arguments)]
pub fn contact_compliance_gap(
    g: &PairGeometry,
    wheel: Wheel,
    material: &Material,
    mate: &Material,
    spec: &FeSpec,
    pc: &PairContactSpec,
    n: usize,
    w_design: f64,
    title: &str,
    tick: &(dyn Fn(u64) + Sync),
) -> Result<ContactResult, String> {
    let w = wheel_of(g, wheel);
    let es = e_star(material, mate);
    let loads: Vec<f64> = CONTACT_LOAD_FACTORS.iter().map(|f| f * w_design).collect();
    let w_max = loads.iter().copied().fold(0.0, f64::max);
    let w_min = loads.iter().copied().fold(f64::INFINITY, f64::min);
    let hz_at = |r: f64| {
        let s = g.s_at_radius(wheel, r);
        HertzCtx {
            rho_self_m: g.curvature_radius_at(wheel, s).max(1e-6),
            rho_mate_m: g.curvature_radius_at(other_wheel(wheel), s).max(1e-6),
            e_star_pa: es,
        }
    };
    let radii: Vec<f64> = profile_radii(g, wheel, n)
        .into_iter()
        .map(|r| contact_radius_inside_tips(g, wheel, r, hz_at(r).half_width(w_max)))
        .collect();
    let i_design = CONTACT_LOAD_FACTORS
        .iter()
        .position(|f| (*f - 1.0).abs() < 1e-12)
        .unwrap_or(0);
    type Pos = (Vec<PairState>, usize, FeStats, String, f64, f64);
    let results: Vec<Result<Pos, String>> = radii
        .par_iter()
        .enumerate()
        .map(|(k, &rc)| {
            let t0 = Instant::now();
            let hz = hz_at(rc);
            let e_arc = match pc.size_over_a_min {
                Some(q) => q * hz.half_width(w_min) / spec.refine.max(1) as f64,
                None => crate::solvers::contact2d::coy_chao_element_size(
                    hz.half_width(w_design),
                    1.0,
                ),
            };
            let zone = pc.zone_over_a_max * hz.half_width(w_max) + 1.5 * e_arc;
            let pcm = pair_contact(g, wheel, material, mate, spec, rc, e_arc, zone)?;
            // First guess of the drive angle: a pair compliance of 2 / (E' 1e-1) per unit
            // width is the right order for a 2D tooth pair (secant steps correct it).
            let c_guess = 20.0 / e_plane_of(material);
            let phi0 = w_min * c_guess / w.base_radius_m;
            let (states, solves) = pcm.solve_loads(&loads, phi0, pc.load_tol)?;
            let deck = if k == radii.len() / 2 {
                let st = &states[i_design];
                format!(
                    "$ {title}: 2D tooth-pair contact at r = {:.4} mm (mate r = {:.4} mm), plane strain,\n\
                     $ CGAP pairs across the contact zone; UNITS mm, N, MPa, thickness 1 mm.\n\
                     $ Body 1 (grids 1..{}): this tooth + rim, its inner arc (and any cut faces) driven by a\n\
                     $ rigid rotation of {:.6e} rad about the gear centre (origin); body 2: the mate, rim\n\
                     $ clamped. Contact force {:.3} N/mm = the design line load (70 N m class).\n{}",
                    rc * MM,
                    pcm.radius_m[1] * MM,
                    pcm.problem.bodies[0].mesh.nodes.len(),
                    st.phi,
                    st.line_load_n_per_m / MM,
                    pcm.at(st.phi).to_bdf(&format!("{title}-contact-gap"))
                )
            } else {
                String::new()
            };
            tick(1);
            let el: usize = pcm.problem.bodies.iter().map(|b| b.mesh.elements.len()).sum();
            let gr: usize = pcm.problem.bodies.iter().map(|b| b.mesh.nodes.len()).sum();
            let st = FeStats {
                elements: el,
                hexa: 0,
                penta: 0,
                grids: gr,
                dofs: states.first().map_or(0, |s| s.equations),
                nnz_l: 0,
                solves,
                build_s: 0.0,
                assemble_s: 0.0,
                factor_s: 0.0,
                solve_s: t0.elapsed().as_secs_f64(),
            };
            Ok((states, solves, st, deck, pcm.h_centre_m[0], e_arc))
        })
        .collect();
    let mut out = ContactResult {
        radii_m: radii.clone(),
        roll_angle_deg: radii.iter().map(|&r| roll_deg(w, r)).collect(),
        line_load_n_per_m: w_design,
        compliance_m2_per_n: Vec::new(),
        half_width_m: Vec::new(),
        line_loads_n_per_m: loads.clone(),
        deflection_m: Vec::new(),
        h_centre_m: Vec::new(),
        stats: FeStats::default(),
        sample_deck: String::new(),
        method: "fe-gap".into(),
        fe_half_width_m: Vec::new(),
        mate_compliance_m2_per_n: Vec::new(),
        element_size_m: Vec::new(),
    };
    let mut stats = FeStats::default();
    for (k, r) in results.into_iter().enumerate() {
        let (states, _solves, st, deck, h, e_arc) = r?;
        // Secant compliance at the achieved load (within the tolerance of the target).
        let c: Vec<f64> = states
            .iter()
            .map(|s| s.approach_m[0] / s.line_load_n_per_m)
            .collect();
        out.compliance_m2_per_n.push(c[i_design]);
        out.deflection_m
            .push(c.iter().zip(&loads).map(|(c, l)| c * l).collect());
        out.half_width_m.push(hz_at(radii[k]).half_width(w_design));
        out.fe_half_width_m.push(states[i_design].half_width_m);
        out.mate_compliance_m2_per_n
            .push(states[i_design].approach_m[1] / states[i_design].line_load_n_per_m);
        out.element_size_m.push(e_arc);
        out.h_centre_m.push(h);
        stats.elements += st.elements;
        stats.grids += st.grids;
        stats.dofs += st.dofs;
        stats.solves += st.solves;
        stats.solve_s += st.solve_s;
        if !deck.is_empty() {
            out.sample_deck = deck;
        }
    }
    out.stats = stats;
    Ok(out)
}

/// MAT1 1 in the decks' units (mm, N, MPa).
fn mat1_mpa(w: &mut Writer, material: &Material) {
    w.fields(
        "MAT1",
        &[
            1u32.into(),
            (material.youngs_modulus_pa * 1e-6).into(),
            Value::Blank,
            material.poisson_ratio.into(),
        ],
    );
}

/// CORD2C 1: origin at the gear centre, z along the face, x along +x (the cut-face rollers'
/// frame).
fn gear_centre_frame(w: &mut Writer) {
    w.fields(
        "CORD2C",
        &[
            1u32.into(),
            0u32.into(),
            0.0.into(),
            0.0.into(),
            0.0.into(),
            0.0.into(),
            0.0.into(),
            1.0.into(),
            1.0.into(),
            0.0.into(),
            0.0.into(),
        ],
    );
}

/// Which section nodes lie on the rim cut faces.
fn cut_mask(sec: &Section) -> Vec<bool> {
    let mut is_cut = vec![false; sec.nodes.len()];
    for &c in &sec.cut {
        is_cut[c] = true;
    }
    is_cut
}

/// Plane-strain modulus E / (1 - nu^2) [Pa].
fn e_plane_of(m: &Material) -> f64 {
    m.youngs_modulus_pa / (1.0 - m.poisson_ratio.powi(2))
}

/// Assemble the `tooth-compliance/1` document of one wheel.
pub fn compliance_file(
    body: &BodyResult,
    contact: &ContactResult,
    material: &Material,
    deck_path: &str,
    mesh_path: &str,
) -> ToothComplianceFile {
    let w = &body.deck.profile.wheel;
    let n = body.n();
    let points = body
        .deck
        .points
        .iter()
        .map(|p| CompliancePoint {
            id: p.id,
            roll_angle_deg: p.roll_angle_deg,
            radius_m: p.radius_m,
            face_position_m: p.face_m,
        })
        .collect();
    ToothComplianceFile {
        format: crate::formats::compliance::FORMAT.into(),
        gear: file_gear(w),
        material: file_material(material),
        points,
        body_compliance_m_per_n: (0..n)
            .map(|i| body.c[i * n..(i + 1) * n].to_vec())
            .collect(),
        // The +-1 neighbours' rim coupling, when the body model meshed them.
        neighbour_body_compliance_m_per_n: {
            let m: std::collections::BTreeMap<String, Vec<Vec<f64>>> = body
                .cross
                .iter()
                .filter(|(o, _)| o.abs() == 1)
                .map(|(o, c)| {
                    (
                        format!("{o:+}"),
                        (0..n).map(|i| c[i * n..(i + 1) * n].to_vec()).collect(),
                    )
                })
                .collect();
            (!m.is_empty()).then_some(m)
        },
        contact: ContactCompliance {
            roll_angle_deg: contact.roll_angle_deg.clone(),
            line_load_n_per_m: contact.line_load_n_per_m,
            compliance_m_per_n: contact.compliance_m2_per_n.clone(),
            method: contact.method.clone(),
            line_loads_n_per_m: Some(contact.line_loads_n_per_m.clone()),
            deflection_m: Some(contact.deflection_m.clone()),
        },
        provenance: Provenance {
            engine: "gearfe".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            deck: deck_path.into(),
            mesh: mesh_path.into(),
            elements: body.stats.elements as u64,
            dofs: body.stats.dofs as u64,
            created_utc: utc_now(),
            // The contact table comes from the 2D models: their sample deck (written next to
            // the body deck by `gearfe compliance`), element total and solve count.
            contact_deck: deck_path
                .strip_suffix("-body.bdf")
                .map(|stem| format!("{stem}-contact.bdf")),
            contact_elements: Some(contact.stats.elements as u64),
            contact_solves: Some(contact.stats.solves as u64),
        },
    }
}

/// Hertz-type reference formulas for one tooth's local compliance at a contact point (per
/// unit line load) [m^2/N], for the comparison of fig. 3.11 (gear-domain.md section 2.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HertzRefs {
    /// Weber (1949): surface to the tooth centre line (the FE reference points).
    pub weber: f64,
    /// Johnson (1985): approach of the cylinder's far field (centre of curvature), one body.
    pub johnson: f64,
    /// Palmgren (1959), empirical steel roller (half of the two-body approach).
    pub palmgren: f64,
}

/// The reference formulas at line load `w` [N/m], half-width `a`, curvature `rho`, distance to
/// the centre line `h` [m].
pub fn hertz_refs(m: &Material, w: f64, a: f64, rho: f64, h: f64, face_m: f64) -> HertzRefs {
    let nu = m.poisson_ratio;
    let k = (1.0 - nu * nu) / (PI * m.youngs_modulus_pa);
    let weber = 2.0 * k * ((2.0 * h / a).ln() - nu / (2.0 * (1.0 - nu)));
    let johnson = k * (2.0 * (4.0 * rho / a).ln() - 1.0);
    // Palmgren: delta = 3.84e-5 Q^0.9 / l^0.8 [mm; N, mm] for two steel bodies; half per
    // tooth; scaled by E_steel / E for other materials (its E is 206 GPa class steel).
    let q = w * face_m;
    let l_mm = face_m * MM;
    let d_mm = 3.84e-5 * q.powf(0.9) / l_mm.powf(0.8);
    let palmgren = 0.5 * d_mm / MM / w * (206e9 / m.youngs_modulus_pa);
    HertzRefs {
        weber,
        johnson,
        palmgren,
    }
}

// ------------------------------------------------------------------------------------------
// Whole runs, references, convergence, static-TE comparison
// ------------------------------------------------------------------------------------------

/// One wheel's FE compliance (3D body + 2D contact) and its file.
#[derive(Clone, Debug)]
pub struct WheelRun {
    pub wheel: Wheel,
    pub body: BodyResult,
    /// C_c from the 2D tooth-pair gap-contact solves (the file's source).
    pub contact: ContactResult,
    /// C_c from the earlier Hertz-pressure 2D model (for comparison only).
    pub contact_hertz: ContactResult,
    pub file: ToothComplianceFile,
    pub seconds: f64,
}

/// Design line load of a rig at `torque_nm` on the pinion: T / (r_b1 b) [N/m].
pub fn design_line_load(g: &PairGeometry, torque_nm: f64) -> f64 {
    torque_nm / g.pinion.base_radius_m / g.face_width_m
}

/// Compute C_B and C_c of `wheel` of `rig` at the design torque; `tick` counts solves
/// (body RHS + contact positions).
pub fn run_wheel(
    rig: &super::rig::Rig,
    wheel: Wheel,
    spec: &FeSpec,
    design_torque_nm: f64,
    contact_points: usize,
    names: (&str, &str),
    tick: &(dyn Fn(u64) + Sync),
) -> Result<WheelRun, String> {
    let t0 = Instant::now();
    let g = &rig.geometry;
    let (m, mate) = match wheel {
        Wheel::Pinion => (&rig.pinion_material, &rig.gear_material),
        Wheel::Gear => (&rig.gear_material, &rig.pinion_material),
    };
    let title = format!(
        "{}-{}",
        if rig.file.name.is_empty() {
            "rig"
        } else {
            &rig.file.name
        },
        wheel.as_str()
    );
    let body = body_compliance(g, wheel, m, spec, &title, tick)?;
    let w = design_line_load(g, design_torque_nm);
    let contact = contact_compliance_gap(
        g,
        wheel,
        m,
        mate,
        spec,
        &PairContactSpec::default(),
        contact_points,
        w,
        &title,
        tick,
    )?;
    let contact_hertz =
        contact_compliance(g, wheel, m, mate, spec, contact_points, w, &title, &|_| {})?;
    let file = compliance_file(&body, &contact, m, names.0, names.1);
    Ok(WheelRun {
        wheel,
        body,
        contact,
        contact_hertz,
        file,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Solves `run_wheel` performs (for a progress bar).
pub fn solve_count(spec: &FeSpec, contact_points: usize) -> u64 {
    let nf = spec.n_face.max(1);
    let strips = if spec.use_symmetry {
        nf.div_ceil(2)
    } else {
        nf
    };
    (spec.n_profile.max(2) * strips + contact_points) as u64
}

/// Weber & Banaschek (1953) type single-tooth body compliance per unit face width [m^2/N]
/// for a normal load at radius `rc`, **on the generated profile** (involute + trochoidal
/// fillet down to the root circle): bending, shear (factor 1.2) and compression of the
/// variable section by the energy method (Weber 1949; Yang & Lin 1987), plus the gear-body
/// (fillet-foundation) term of Sainsot, Velex & Duverger (2004) with the coefficients of
/// gear-domain.md section 2.3(b), measured to the tooth centre line (the FE reference). Plane
/// strain. (`gear::compliance::tooth_parts` is the same model on the simplified profile the
/// analytic STE source uses: a radial line below the base circle.)
pub fn weber_banaschek_body(prof: &ToothProfile, m: &Material, rc: f64) -> f64 {
    let w = &prof.wheel;
    let ep = m.youngs_modulus_pa / (1.0 - m.poisson_ratio * m.poisson_ratio);
    let gm = m.youngs_modulus_pa / (2.0 * (1.0 + m.poisson_ratio));
    let rc = rc.clamp(w.base_radius_m * (1.0 + 1e-9), w.tip_radius_m);
    let psi_c = prof.half_angle(rc);
    let a1 = (w.base_radius_m / rc).acos() - psi_c;
    let (hc, yc) = (rc * psi_c.sin(), rc * psi_c.cos());
    let rf = w.root_radius_m;
    let (ca, sa) = (a1.cos(), a1.sin());
    let n = 2000;
    let (mut kb, mut ks, mut ka) = (0.0, 0.0, 0.0);
    let mut prev: Option<(f64, f64)> = None;
    for i in 0..=n {
        // Cluster towards the root where the fillet widens fast.
        let t = (i as f64 / n as f64).powi(2);
        let rho = rf + (rc - rf) * t;
        let p = prof.half_angle(rho);
        let (h, y) = (rho * p.sin(), rho * p.cos());
        if let Some((h0, y0)) = prev {
            let hm = 0.5 * (h + h0);
            let ym = 0.5 * (y + y0);
            let dy = y - y0;
            let area = 2.0 * hm;
            let inertia = (2.0 * hm).powi(3) / 12.0;
            let arm = (yc - ym) * ca - hc * sa;
            kb += arm * arm / (ep * inertia) * dy;
            ks += 1.2 * ca * ca / (gm * area) * dy;
            ka += sa * sa / (ep * area) * dy;
        }
        prev = Some((h, y));
    }
    let theta_f = prof.root_fillet_half_angle_rad;
    let s_f = 2.0 * rf * theta_f;
    let u_f = yc - hc * a1.tan() - rf;
    let hf = rf / w.bore_radius_m;
    let coef = |a: f64, b: f64, c: f64, d: f64, e: f64, f: f64| {
        a / (theta_f * theta_f) + b * hf * hf + c * hf / theta_f + d / theta_f + e * hf + f
    };
    let l = coef(-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045);
    let mm = coef(60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086);
    let pp = coef(-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236);
    let q = coef(
        -6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904,
    );
    let x = u_f / s_f;
    let found = ca * ca / ep * (l * x * x + mm * x + pp * (1.0 + q * a1.tan().powi(2)));
    kb + ks + ka + found.max(0.0)
}

/// Stiffness comparison at the pitch point (per unit face width) [N/m^2].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PitchSummary {
    /// FE body compliance of one tooth under a uniform line load at the profile position
    /// nearest the pitch point [m^2/N].
    pub fe_body_m2_per_n: f64,
    /// FE contact compliance of one tooth there (design load) [m^2/N].
    pub fe_contact_m2_per_n: f64,
    /// Radius of that profile position [m].
    pub radius_m: f64,
    /// Single-pair stiffness of two such teeth (body + contact, both teeth) [N/m^2].
    pub fe_pair_stiffness: f64,
    /// Weber-Banaschek-type tooth (energy method on the generated profile + Sainsot
    /// foundation) body compliance [m^2/N] ([`weber_banaschek_body`]).
    pub weber_body_m2_per_n: f64,
    /// The same model on the analytic STE source's simplified profile
    /// (`gear::compliance::tooth_parts`) [m^2/N].
    pub weber_simplified_body_m2_per_n: f64,
    /// Weber's flattening (to the centre line) at the design load [m^2/N].
    pub weber_contact_m2_per_n: f64,
    pub weber_pair_stiffness: f64,
    /// ISO 6336-1 single stiffness c' (C_M = 0.8) and theoretical c'_th = c' / C_M [N/m^2].
    pub iso_c_prime: f64,
    pub iso_c_prime_th: f64,
}

/// Pitch-point stiffness of a pair whose two teeth both have `run`'s compliance (equal
/// wheels), against ISO 6336 and the Weber-type model.
pub fn pitch_summary(rig: &super::rig::Rig, run: &WheelRun) -> PitchSummary {
    let g = &rig.geometry;
    let w = wheel_of(g, run.wheel);
    let m = match run.wheel {
        Wheel::Pinion => &rig.pinion_material,
        Wheel::Gear => &rig.gear_material,
    };
    let rp = g.radius_at(run.wheel, g.s_pitch_m);
    let pts = &run.body.deck.points;
    let nf = run.body.deck.n_face;
    let a = (0..run.body.deck.n_profile)
        .min_by(|&x, &y| {
            (pts[x * nf].radius_m - rp)
                .abs()
                .total_cmp(&(pts[y * nf].radius_m - rp).abs())
        })
        .unwrap_or(0);
    let r = pts[a * nf].radius_m;
    let q = run.body.line_load_compliance(a);
    let cc = interp(&run.contact.radii_m, &run.contact.compliance_m2_per_n, r);
    let tp = super::compliance::tooth_parts(w, m, r);
    let wb = weber_banaschek_body(&run.body.deck.profile, m, r);
    let wl = run.contact.line_load_n_per_m;
    let s = g.s_at_radius(run.wheel, r);
    let hz = HertzCtx {
        rho_self_m: g.curvature_radius_at(run.wheel, s),
        rho_mate_m: g.curvature_radius_at(other_wheel(run.wheel), s),
        e_star_pa: e_star(&rig.pinion_material, &rig.gear_material),
    };
    let refs = hertz_refs(
        m,
        wl,
        hz.half_width(wl),
        hz.rho_self_m,
        tp.h_centre_m,
        w.face_width_m,
    );
    let cp = super::compliance::iso_c_prime_si(g, &rig.pinion_material, &rig.gear_material);
    PitchSummary {
        fe_body_m2_per_n: q,
        fe_contact_m2_per_n: cc,
        radius_m: r,
        fe_pair_stiffness: 1.0 / (2.0 * (q + cc)),
        weber_body_m2_per_n: wb,
        weber_simplified_body_m2_per_n: tp.total(),
        weber_contact_m2_per_n: refs.weber,
        weber_pair_stiffness: 1.0 / (2.0 * (wb + refs.weber)),
        iso_c_prime: cp,
        iso_c_prime_th: cp / 0.8,
    }
}

fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if n == 0 {
        return 0.0;
    }
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let i = xs.partition_point(|&t| t <= x).clamp(1, n - 1);
    let f = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
    ys[i - 1] * (1.0 - f) + ys[i] * f
}

/// One row of a mesh-convergence study.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ConvergenceRow {
    pub refine: usize,
    pub elements: usize,
    pub dofs: usize,
    /// C_B diagonal at the pitch-nearest profile position, mid-face [m/N].
    pub c_diag_pitch_mid: f64,
    /// Uniform line-load body compliance there [m^2/N].
    pub q_line_pitch: f64,
    /// Mean of |C_B| over all entries [m/N].
    pub c_mean: f64,
    pub seconds: f64,
}

/// Body-compliance convergence over refinement levels 1..=`levels`.
pub fn convergence(
    rig: &super::rig::Rig,
    wheel: Wheel,
    spec: &FeSpec,
    levels: &[usize],
    tick: &(dyn Fn(u64) + Sync),
) -> Result<Vec<ConvergenceRow>, String> {
    let g = &rig.geometry;
    let m = match wheel {
        Wheel::Pinion => &rig.pinion_material,
        Wheel::Gear => &rig.gear_material,
    };
    let rp = g.radius_at(wheel, g.s_pitch_m);
    let mut rows = Vec::new();
    for &lv in levels {
        let t0 = Instant::now();
        // The own tooth's block refined; the neighbours are copies of it and refine with it
        // (meshing them here would triple the finest model).
        let sp = FeSpec {
            refine: lv,
            neighbour_teeth: 0,
            ..spec.clone()
        };
        let b = body_compliance(g, wheel, m, &sp, &format!("convergence-r{lv}"), tick)?;
        let nf = b.deck.n_face;
        let pts = &b.deck.points;
        let a = (0..b.deck.n_profile)
            .min_by(|&x, &y| {
                (pts[x * nf].radius_m - rp)
                    .abs()
                    .total_cmp(&(pts[y * nf].radius_m - rp).abs())
            })
            .unwrap_or(0);
        let i = a * nf + nf / 2;
        let n = b.n();
        rows.push(ConvergenceRow {
            refine: lv,
            elements: b.stats.elements,
            dofs: b.stats.dofs,
            c_diag_pitch_mid: b.at(i, i),
            q_line_pitch: b.line_load_compliance(a),
            c_mean: b.c.iter().map(|v| v.abs()).sum::<f64>() / (n * n) as f64,
            seconds: t0.elapsed().as_secs_f64(),
        });
    }
    Ok(rows)
}

/// A copy of `rig` whose compliance comes from tooth-compliance/1 files (absolute paths).
pub fn rig_with_files(
    rig: &super::rig::Rig,
    pinion_file: &std::path::Path,
    gear_file: &std::path::Path,
) -> Result<super::rig::Rig, String> {
    let mut f = rig.file.clone();
    f.compliance.model = super::rig::ComplianceModel::File;
    f.compliance.pinion_file = Some(pinion_file.to_path_buf());
    f.compliance.gear_file = Some(gear_file.to_path_buf());
    super::rig::Rig::from_file(f, "", rig.path.as_deref()).map_err(|e| e.to_string())
}
