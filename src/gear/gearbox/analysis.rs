//! Analyses of a generated gearbox deck: assembly, normal modes, strain-energy classification
//! and the bearing-support stiffness.
//!
//! Modes come from `solvers::modes` (the SOL 103 solver), with its Sturm check.

use super::generate::{GearboxDeck, Part};
use crate::assembly::{self, ElemMatrix, Library, Pattern};
use crate::model::{constraints, DofMap, Model};
use crate::solvers::factor::SymmetricFactor;

use std::collections::BTreeMap;

/// A model assembled from deck text.
pub struct Assembled {
    pub model: Model,
    pub dofs: DofMap,
    pub pattern: Pattern,
    pub lib: Library,
    /// Lower-triangle values of K_ff and M_ff on `pattern`.
    pub k: Vec<f64>,
    pub m: Vec<f64>,
}

/// Analysis failure, fully formatted.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{0}")]
pub struct AnalysisError(pub String);

fn err(s: impl Into<String>) -> AnalysisError {
    AnalysisError(s.into())
}

/// Parse, build and assemble a deck.
pub fn assemble(name: &str, text: &str) -> Result<Assembled, AnalysisError> {
    let read = crate::deck::read_deck_str(name, text);
    if read.has_errors() {
        return Err(err(read.render()));
    }
    let (model, diags) = crate::model::build::build_model(&read.deck);
    let Some(model) = model else {
        return Err(err(diags.render(&read.sources)));
    };
    if diags.has_errors() {
        return Err(err(diags.render(&read.sources)));
    }
    let lib = Library::for_model(&model);
    let touched = assembly::assemble::touched_components(&model, |e| lib.touched(&model, e));
    let (dofs, _summary, d) = constraints::dof_map(&model, None, &touched);
    if let Some(e) = d.iter().find(|d| d.is_error()) {
        return Err(err(format!("{e:?}")));
    }
    let pattern = Pattern::build(&model, &dofs);
    let fails = |f: Vec<assembly::ElementFailure>| {
        let ds = crate::solvers::element_failures(&model, f);
        err(ds
            .iter()
            .map(|d| d.message.clone())
            .collect::<Vec<_>>()
            .join("\n"))
    };
    let k =
        assembly::assemble(&model, &dofs, &pattern, |e| lib.stiffness(&model, e)).map_err(fails)?;
    let m = assembly::assemble(&model, &dofs, &pattern, |e| lib.mass(&model, e)).map_err(fails)?;
    Ok(Assembled {
        model,
        dofs,
        pattern,
        lib,
        k,
        m,
    })
}

/// y = A x for a symmetric matrix stored as its lower triangle on `p` (the solvers' product).
pub fn sym_matvec(p: &Pattern, vals: &[f64], x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; p.n()];
    crate::solvers::lanczos::SymCsc {
        pattern: p,
        values: vals,
    }
    .mul_vec(x, &mut y);
    y
}

/// Eigenpairs: omega^2 ascending and M-orthonormal free-set vectors.
#[derive(Clone, Debug)]
pub struct EigenSolution {
    pub omega2: Vec<f64>,
    pub vectors: Vec<Vec<f64>>,
    /// Lanczos steps used.
    pub steps: usize,
    /// Sturm check of the solver (eigenvalues below the upper bound counted by LDL^T inertia
    /// vs found): (count, found).
    pub sturm: (usize, usize),
    /// Largest relative residual ||K x - lambda M x|| / ||K x||.
    pub max_residual: f64,
}

impl EigenSolution {
    pub fn sturm_passed(&self) -> bool {
        self.sturm.0 == self.sturm.1
    }
}

/// The `nev` lowest eigenpairs of K x = omega^2 M x (`solvers::modes`: shift-invert block
/// Lanczos with the LDL^T Sturm check).
pub fn eigen(a: &Assembled, nev: usize) -> Result<EigenSolution, AnalysisError> {
    let req = crate::solvers::modes::ModeRequest::lowest(nev.min(a.pattern.n()));
    let m = crate::solvers::modes::solve(&a.pattern, &a.k, &a.m, &req)
        .map_err(|e| err(format!("normal modes failed: {e}")))?;
    Ok(EigenSolution {
        omega2: m.eigenvalues.clone(),
        vectors: (0..m.len()).map(|i| m.shape(i)).collect(),
        steps: m.stats.steps,
        sturm: (m.sturm.count, m.sturm.found),
        max_residual: m.residuals.iter().fold(0.0f64, |x, r| x.max(*r)),
    })
}

/// Mode class by strain energy (and, for the casing, by how the energy is spread).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeClass {
    /// Gearbox moving on its rubber mounts.
    Mount,
    /// Gears turning together against the couplings.
    Coupling,
    /// Shaft bending on the bearings (with the casing lightly coupled).
    Shaft,
    /// Mesh stretching (gears against each other).
    Mesh,
    /// Bending of one casing plate (or of the two bearing plates).
    CasingPlate,
    /// Gearbox twist: the box shearing about its own axes, energy over most walls.
    Twist,
}

impl ModeClass {
    pub fn name(self) -> &'static str {
        match self {
            ModeClass::Mount => "mount",
            ModeClass::Coupling => "coupling",
            ModeClass::Shaft => "shaft",
            ModeClass::Mesh => "mesh",
            ModeClass::CasingPlate => "casing plate",
            ModeClass::Twist => "twist",
        }
    }
}

/// One classified mode.
#[derive(Clone, Debug, serde::Serialize)]
pub struct GearboxMode {
    pub mode: usize,
    pub freq_hz: f64,
    pub class: ModeClass,
    /// Strain-energy fraction per part (sums to 1).
    pub strain: BTreeMap<&'static str, f64>,
    /// Kinetic-energy fraction: casing, shafts, gears.
    pub kinetic_casing: f64,
    pub kinetic_shafts_gears: f64,
    /// Twist measure: net rotation about y of the side plates against each other, relative
    /// to the mode's rms displacement (1 = pure twist). Diagnostic only.
    pub twist_index: f64,
}

/// Element matrices of the stiffness and mass, in CD frames, with their G-set indices.
struct ElemSet {
    parts: Vec<Option<Part>>,
    k: Vec<Option<(Vec<Option<usize>>, ElemMatrix)>>,
    m: Vec<Option<(Vec<Option<usize>>, ElemMatrix)>>,
}

fn elem_set(a: &Assembled, deck: &GearboxDeck) -> Result<ElemSet, AnalysisError> {
    let mut out = ElemSet {
        parts: Vec::new(),
        k: Vec::new(),
        m: Vec::new(),
    };
    for e in &a.model.elements {
        out.parts.push(deck.parts.get(&e.id.0).copied());
        for (which, list) in [(0, &mut out.k), (1, &mut out.m)] {
            let r = if which == 0 {
                a.lib.stiffness(&a.model, e)
            } else {
                a.lib.mass(&a.model, e)
            };
            let em = r.map_err(|x| err(format!("{} {}: {x}", e.card, e.id.0)))?;
            list.push(em.map(|mut em| {
                assembly::assemble::to_global_frames(&a.model, &mut em);
                let g = em.dofs.iter().map(|&(n, c)| a.dofs.g_index(n, c)).collect();
                (g, em)
            }));
        }
    }
    Ok(out)
}

fn quad(g: &[Option<usize>], m: &nalgebra::DMatrix<f64>, u: &[f64]) -> f64 {
    let ue: Vec<f64> = g.iter().map(|i| i.map_or(0.0, |i| u[i])).collect();
    let mut s = 0.0;
    for i in 0..ue.len() {
        if ue[i] == 0.0 {
            continue;
        }
        for j in 0..ue.len() {
            s += ue[i] * m[(i, j)] * ue[j];
        }
    }
    s
}

/// Modes of the deck, classified. `nev` modes.
pub fn modes(
    a: &Assembled,
    deck: &GearboxDeck,
    nev: usize,
) -> Result<(Vec<GearboxMode>, EigenSolution), AnalysisError> {
    let sol = eigen(a, nev)?;
    let set = elem_set(a, deck)?;
    let side_nodes: Vec<(usize, f64)> = a
        .model
        .nodes
        .iter()
        .enumerate()
        .filter(|(_, n)| n.id.0 < 200_001)
        .map(|(i, n)| (i, n.x[1]))
        .collect();
    let ly = side_nodes.iter().map(|x| x.1).fold(0.0f64, f64::max);
    let mut out = Vec::new();
    for (k, (w2, phi_f)) in sol.omega2.iter().zip(&sol.vectors).enumerate() {
        let u = a.dofs.expand_g(phi_f);
        let mut strain: BTreeMap<&'static str, f64> = BTreeMap::new();
        let mut total = 0.0;
        for (ei, em) in set.k.iter().enumerate() {
            let Some((g, m)) = em else { continue };
            let e = 0.5 * quad(g, &m.m, &u);
            let name = set.parts[ei].map_or("other", |p| p.name());
            *strain.entry(name).or_default() += e;
            total += e;
        }
        if total > 0.0 {
            strain.values_mut().for_each(|v| *v /= total);
        }
        let (mut kc, mut ks, mut kt) = (0.0, 0.0, 0.0);
        for (ei, em) in set.m.iter().enumerate() {
            let Some((g, m)) = em else { continue };
            let e = quad(g, &m.m, &u);
            kt += e;
            match set.parts[ei] {
                Some(p) if p.is_casing() => kc += e,
                Some(Part::Shaft) | Some(Part::GearMass) => ks += e,
                _ => {}
            }
        }
        if kt > 0.0 {
            kc /= kt;
            ks /= kt;
        }
        // Twist index: rotation of the y = 0 and y = W side plates about y (from their
        // T1(z) slope), opposite in sign for a twist.
        let twist_index = {
            let mut rot = [0.0f64; 2];
            let mut cnt = [0usize; 2];
            let mut rms = 0.0;
            let mut nr = 0usize;
            for &(i, y) in &side_nodes {
                let node = crate::ids::NodeIdx(i as u32);
                let ux = a.dofs.g_index(node, 0).map_or(0.0, |g| u[g]);
                let uz = a.dofs.g_index(node, 2).map_or(0.0, |g| u[g]);
                let uy = a.dofs.g_index(node, 1).map_or(0.0, |g| u[g]);
                rms += ux * ux + uy * uy + uz * uz;
                nr += 1;
                let x = a.model.nodes[i].x;
                let side = if y.abs() < 1e-9 {
                    0
                } else if (y - ly).abs() < 1e-9 {
                    1
                } else {
                    continue;
                };
                // rotation about y: (dz x - dx z) / r^2 about the plate centre, summed
                let (cx, cz) = (x[0], x[2]);
                rot[side] += uz * cx - ux * cz;
                cnt[side] += 1;
            }
            let rms = (rms / nr.max(1) as f64).sqrt();
            if rms > 0.0 && cnt[0] > 0 && cnt[1] > 0 {
                let r0 = rot[0] / cnt[0] as f64;
                let r1 = rot[1] / cnt[1] as f64;
                ((r0 - r1) / 2.0).abs() / (rms * 0.1)
            } else {
                0.0
            }
        };
        let f = strain_class(&strain, kc, ks);
        out.push(GearboxMode {
            mode: k + 1,
            freq_hz: w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI),
            class: f,
            strain,
            kinetic_casing: kc,
            kinetic_shafts_gears: ks,
            twist_index,
        });
    }
    Ok((out, sol))
}

fn strain_class(s: &BTreeMap<&'static str, f64>, _kc: f64, _ks: f64) -> ModeClass {
    let get = |k: &str| s.get(k).copied().unwrap_or(0.0);
    let casing: f64 = [
        "front_plate",
        "back_plate",
        "side_plate_y0",
        "side_plate_y1",
        "base_plate",
        "top_plate",
        "boss",
        "patch",
    ]
    .iter()
    .map(|k| get(k))
    .sum();
    if get("mount") > 0.5 {
        return ModeClass::Mount;
    }
    if get("coupling") > 0.5 {
        return ModeClass::Coupling;
    }
    if get("mesh") > 0.5 {
        return ModeClass::Mesh;
    }
    if get("shaft") + get("bearing") > 0.3 {
        return ModeClass::Shaft;
    }
    // Casing: one wall (or the pair of bearing plates) holding most of the casing energy is a
    // plate mode; energy spread over the box is a twist.
    let walls = [
        get("front_plate") + get("back_plate") + get("boss") + get("patch"),
        get("side_plate_y0"),
        get("side_plate_y1"),
        get("base_plate"),
        get("top_plate"),
    ];
    let max = walls.iter().copied().fold(0.0, f64::max);
    if casing > 0.0 && max / casing > 0.6 {
        ModeClass::CasingPlate
    } else {
        ModeClass::Twist
    }
}

/// Bearing-support stiffness in the mesh-load direction.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SupportStiffness {
    /// Load direction at each bearing (pinion x=0, pinion x=L, gear x=0, gear x=L), basic.
    pub directions: [[f64; 3]; 4],
    /// Direct compliance matrix C[i][j]: displacement of bearing i along its direction per
    /// unit force at bearing j along its direction [m/N].
    pub compliance_m_per_n: [[f64; 4]; 4],
    /// 1 / C[i][i] [N/m]: a unit load at one bearing (the 12-DOF model's k_b, each bearing
    /// to ground).
    pub direct_n_per_m: [f64; 4],
    /// Mean of `direct_n_per_m` [N/m].
    pub mean_direct_n_per_m: f64,
    /// Under the mesh load (pinion bearings +n, gear bearings -n, shared by the lever rule):
    /// force / displacement at each bearing [N/m].
    pub mesh_load_n_per_m: [f64; 4],
    /// Mean of `mesh_load_n_per_m`.
    pub mean_mesh_load_n_per_m: f64,
}

/// Unit loads at the bearing grids of a casing-only deck (casing + bearings + mounts).
pub fn support_stiffness(
    a: &Assembled,
    deck: &GearboxDeck,
    gear_position: f64,
) -> Result<SupportStiffness, AnalysisError> {
    let fac = SymmetricFactor::new(&a.pattern, &a.k)
        .map_err(|e| err(format!("casing stiffness factorization failed: {e}")))?;
    let n = deck.mesh_direction;
    let dirs = [n, n, [-n[0], -n[1], -n[2]], [-n[0], -n[1], -n[2]]];
    let eqs: Vec<[Option<usize>; 3]> = deck
        .bearing_grids
        .iter()
        .map(|gid| {
            let node = a.model.node_of.get(&crate::ids::GridId(*gid)).copied();
            [0u8, 1, 2].map(|c| node.and_then(|nd| a.dofs.eq(nd, c).map(|e| e.idx())))
        })
        .collect();
    let load = |w: [f64; 4]| -> Vec<f64> {
        let mut f = vec![0.0; a.pattern.n()];
        for i in 0..4 {
            for c in 0..3 {
                if let Some(e) = eqs[i][c] {
                    f[e] += w[i] * dirs[i][c];
                }
            }
        }
        f
    };
    let along = |u: &[f64], i: usize| -> f64 {
        (0..3)
            .map(|c| eqs[i][c].map_or(0.0, |e| u[e]) * dirs[i][c])
            .sum()
    };
    let mut comp = [[0.0; 4]; 4];
    for j in 0..4 {
        let mut w = [0.0; 4];
        w[j] = 1.0;
        let u = fac.solve(&load(w));
        for (i, row) in comp.iter_mut().enumerate() {
            row[j] = along(&u, i);
        }
    }
    let direct = [0, 1, 2, 3].map(|i| 1.0 / comp[i][i]);
    let wl = [
        1.0 - gear_position,
        gear_position,
        1.0 - gear_position,
        gear_position,
    ];
    let u = fac.solve(&load(wl));
    let ml = [0, 1, 2, 3].map(|i| wl[i] / along(&u, i));
    Ok(SupportStiffness {
        directions: dirs,
        compliance_m_per_n: comp,
        direct_n_per_m: direct,
        mean_direct_n_per_m: direct.iter().sum::<f64>() / 4.0,
        mesh_load_n_per_m: ml,
        mean_mesh_load_n_per_m: ml.iter().sum::<f64>() / 4.0,
    })
}
