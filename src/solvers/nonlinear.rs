//! Nonlinear statics with gap contact (SOL 106): incremental load, Newton iteration on the gap
//! states (an active-set method: the open / stick / slip state of every CGAP is re-evaluated
//! at each iterate and the tangent rebuilt), subcases continuing from the previous state.
//!
//! Why this shape:
//! - Everything but the gaps is linear, so the linear stiffness K_lin is assembled once per
//!   SPC set; an iteration adds the gap tangents (36 precomputed positions per gap) to a copy
//!   of its values and refactors on the pattern's one symbolic analysis. A factorization is
//!   reused while the gap tangents are unchanged (piecewise-linear gaps: a state change is the
//!   only reason to refactor, except while slipping).
//! - The gap force law is piecewise linear, so once the states stop changing the Newton step
//!   is exact: convergence requires unchanged states AND the NLPARM criteria (CONV letters,
//!   EPSU / EPSP / EPSW), so a loose tolerance never accepts a wrong active set.
//! - The symmetric tangent (`GapResponse::tangent_sym`) keeps the Cholesky path: only the
//!   slip coupling dF_t/du is dropped, which slows (never misleads) convergence while slipping.
//! - On non-convergence the increment is bisected (up to [`Options::max_bisections`] times,
//!   NASTRAN's MAXBIS default 5; the step never below 1/NINC / 2^5, however many increments
//!   converged in between); if that fails the error names the gaps whose state kept changing
//!   and says what to try.
//!
//! Loads: subcase n applies its LOAD set (and enforced SPC values) as totals; the increments
//! go linearly from the state where subcase n-1 ended (NASTRAN SOL 106 behaviour). The load
//! factor reported per increment runs 0..1 within each subcase.
//!
//! Automatic KA (PGAP KA blank): [`KA_AUTO_FACTOR`] (1000) times the adjacent structure's
//! stiffness along the gap axis, estimated per gap as the larger of the two grids' diagonal
//! stiffness x^T K_nn x (translation block of K_lin, gap axis x). Since the diagonal bounds the
//! grid's point stiffness from above, the penalty flexibility 1/KA is at most 0.1 % of the
//! grid's point flexibility: the penalty error of the approach is about 0.1 % or less
//! (measured in docs/VERIFICATION.md, "Gap contact"). KB blank = 1e-14 KA, KT blank = MU1 KA
//! (QRG defaults).
#![allow(clippy::needless_range_loop)]

use crate::assembly::{self, Library, Pattern};
use crate::diag::Diagnostic;
use crate::elements::gap::{self as gapk, GapFrame, GapProps, GapState, GapStatus};
use crate::ids::{NodeIdx, SetId};
use crate::model::constraints::{self, ConstraintSummary};
use crate::model::{DofMap, DofState, ElementKind, Model, NonlinearParams, Subcase};
use crate::solvers::factor::{FactorError, SymbolicFactor, SymmetricFactor};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use serde::Serialize;
use std::time::Instant;

/// Automatic KA = this factor x the adjacent stiffness along the gap axis.
pub const KA_AUTO_FACTOR: f64 = 1000.0;
/// QRG default KB = this ratio x KA.
pub const KB_DEFAULT_RATIO: f64 = 1e-14;

/// Solver options beyond NLPARM.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Automatic KA factor (see the module docs); overridable for penalty studies.
    pub ka_factor: f64,
    /// Bisections of a failing increment before giving up (NASTRAN MAXBIS default 5).
    pub max_bisections: usize,
    /// NLPARM used when a subcase has none (library callers; decks must select one).
    pub default_params: NonlinearParams,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            ka_factor: KA_AUTO_FACTOR,
            max_bisections: 5,
            default_params: NonlinearParams {
                id: SetId(0),
                ninc: 10,
                max_iter: 25,
                eps_u: 1e-2,
                eps_p: 1e-2,
                eps_w: 1e-2,
                conv_u: false,
                conv_p: true,
                conv_w: true,
                intout: false,
            },
        }
    }
}

/// Gap status as written to results.
pub fn status_name(s: GapStatus, kt: f64) -> &'static str {
    match s {
        GapStatus::Open => "open",
        GapStatus::Stick if kt == 0.0 => "closed",
        GapStatus::Stick => "stick",
        GapStatus::Slip => "slip",
    }
}

/// One gap of the model with its resolved properties.
#[derive(Clone, Debug)]
pub struct GapInfo {
    /// Index into `Model::elements`.
    pub element: usize,
    pub id: u32,
    pub nodes: [NodeIdx; 2],
    pub props: GapProps,
    /// KA was blank and estimated.
    pub ka_auto: bool,
    /// The adjacent stiffness the estimate used (0 when KA was given).
    pub adjacent_stiffness: f64,
    pub frame: GapFrame,
}

/// Result of one gap at the end of an increment (element axes; axial force compression
/// positive; relative displacement d = T (u_A - u_B), its x part closing the gap).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct GapRow {
    pub element: u32,
    pub status: &'static str,
    pub axial_force: f64,
    pub lateral_force_y: f64,
    pub lateral_force_z: f64,
    pub rel_u: f64,
    pub rel_v: f64,
    pub rel_w: f64,
    pub slip_y: f64,
    pub slip_z: f64,
}

/// Convergence report of one converged increment.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct IncrementReport {
    pub subcase: u32,
    /// 1-based increment number within the subcase (bisected increments count separately).
    pub increment: usize,
    /// Load factor reached within the subcase, 0..1.
    pub load_factor: f64,
    pub iterations: usize,
    /// Criteria values at convergence (U: |du|/|u|, P: |r|/|f|, W: |du.r|/(|u| |f|)).
    pub eps_u: f64,
    pub eps_p: f64,
    pub eps_w: f64,
    /// Gap status changes during the iterations of this increment.
    pub state_changes: usize,
    pub factorizations: usize,
    /// How many times this increment's step was halved before it converged.
    pub bisections: usize,
    pub open: usize,
    pub closed: usize,
    pub slipping: usize,
}

/// A converged increment: report and gap results.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct IncrementResult {
    #[serde(flatten)]
    pub report: IncrementReport,
    pub gaps: Vec<GapRow>,
}

/// Result of one subcase (end state), G set in grid CD frames.
#[derive(Clone, Debug)]
pub struct NonlinearResult {
    pub subcase: u32,
    /// Index into [`NonlinearSolution::systems`].
    pub system: usize,
    pub u_g: Vec<f64>,
    pub p_g: Vec<f64>,
    /// SPC forces (constrained components).
    pub q_g: Vec<f64>,
    /// Forces of grounded springs on the grids (with `q_g` the complete reactions).
    pub ground_g: Vec<f64>,
    pub increments: Vec<IncrementResult>,
    /// Gap results at the end of the subcase.
    pub gaps: Vec<GapRow>,
    /// max |f_int - P| over free equations relative to the force scale.
    pub residual: f64,
    /// Committed gap states at the end (for continuation by library callers).
    pub states: Vec<GapState>,
}

/// One constrained system (SPC set).
#[derive(Clone, Debug)]
pub struct System {
    pub spc: Option<SetId>,
    pub dofs: DofMap,
    pub constraints: ConstraintSummary,
    pub nnz: usize,
}

/// Timings [s] and counts.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Timing {
    pub assemble: f64,
    pub factor: f64,
    pub solve: f64,
    pub factorizations: usize,
    pub iterations: usize,
}

#[derive(Clone, Debug)]
pub struct NonlinearSolution {
    pub systems: Vec<System>,
    pub gaps: Vec<GapInfo>,
    pub results: Vec<NonlinearResult>,
    pub timing: Timing,
}

/// Per-system placement of a gap: G indices, free equations, frames and pattern positions.
struct Slot {
    g: [Option<usize>; 6],
    eq: [Option<usize>; 6],
    /// u_basic = rot u_cd for the GA and GB translation triplets.
    rot: Matrix6<f64>,
    /// (a, b, position) for the lower-triangle entries of the 6x6 block.
    pos: Vec<(usize, usize, usize)>,
}

struct Sys {
    spc: Option<SetId>,
    dofs: DofMap,
    summary: ConstraintSummary,
    pattern: Pattern,
    symbolic: SymbolicFactor,
    k_lin: Vec<f64>,
    slots: Vec<Slot>,
}

fn is_gap(e: &crate::model::Element) -> bool {
    matches!(e.kind, ElementKind::Gap { .. })
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn node_rot(model: &Model, n: NodeIdx) -> Matrix3<f64> {
    model.node(n).frame.unwrap_or_else(Matrix3::identity)
}

fn build_system(
    model: &Model,
    lib: &Library,
    spc: Option<SetId>,
    touched: &[u8],
    gaps: &[(usize, [NodeIdx; 2])],
    timing: &mut Timing,
) -> Result<Sys, Vec<Diagnostic>> {
    let (dofs, summary, diags) = constraints::dof_map(model, spc, touched);
    if diags.iter().any(Diagnostic::is_error) {
        return Err(diags);
    }
    let t0 = Instant::now();
    let pattern = Pattern::build(model, &dofs);
    let k_lin = assembly::assemble(model, &dofs, &pattern, |e| {
        if is_gap(e) {
            Ok(None)
        } else {
            lib.stiffness(model, e)
        }
    })
    .map_err(|f| super::element_failures(model, f))?;
    timing.assemble += t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let symbolic = SymbolicFactor::analyze(&pattern)
        .map_err(|e| vec![super::statics::factor_diag(model, &dofs, e)])?;
    timing.factor += t1.elapsed().as_secs_f64();
    let slots = gaps
        .iter()
        .map(|&(_, nodes)| {
            let mut g = [None; 6];
            let mut eq = [None; 6];
            for (k, n) in nodes.iter().enumerate() {
                for c in 0..3u8 {
                    g[3 * k + c as usize] = dofs.g_index(*n, c);
                    eq[3 * k + c as usize] = dofs.eq(*n, c).map(|e| e.idx());
                }
            }
            let mut rot = Matrix6::zeros();
            rot.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&node_rot(model, nodes[0]));
            rot.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&node_rot(model, nodes[1]));
            let mut pos = Vec::new();
            for a in 0..6 {
                for b in 0..6 {
                    if let (Some(ra), Some(cb)) = (eq[a], eq[b]) {
                        if ra >= cb {
                            if let Some(p) = pattern.position(ra, cb) {
                                pos.push((a, b, p));
                            }
                        }
                    }
                }
            }
            Slot { g, eq, rot, pos }
        })
        .collect();
    Ok(Sys {
        spc,
        dofs,
        summary,
        pattern,
        symbolic,
        k_lin,
        slots,
    })
}

/// Resolve PGAP values (automatic KA from the first system's K_lin).
fn resolve_gaps(
    model: &Model,
    sys: &Sys,
    gaps: &[(usize, [NodeIdx; 2])],
    opts: &Options,
) -> Result<Vec<GapInfo>, Vec<Diagnostic>> {
    let mut out = Vec::new();
    let mut diags = Vec::new();
    for (k, &(ei, nodes)) in gaps.iter().enumerate() {
        let e = &model.elements[ei];
        let ElementKind::Gap {
            prop, v, x_axis, ..
        } = &e.kind
        else {
            continue;
        };
        let xa = model.node(nodes[0]).x;
        let xb = model.node(nodes[1]).x;
        let frame = match x_axis {
            Some(x) => GapFrame::from_grids([0.0; 3], (*x).into(), (*v).into()),
            None => GapFrame::from_grids(xa.into(), xb.into(), (*v).into()),
        };
        let frame = match frame {
            Ok(f) => f,
            Err(err) => {
                diags.push(
                    Diagnostic::error("E2401", format!("CGAP {}: {err}", e.id))
                        .with_span_opt(e.span)
                        .with_card("CGAP"),
                );
                continue;
            }
        };
        let x = Vector3::new(frame.t[(0, 0)], frame.t[(0, 1)], frame.t[(0, 2)]);
        let slot = &sys.slots[k];
        // x^T K_nn x with the free CD components of each grid
        let stiff = |side: usize| -> f64 {
            let t = slot.rot.fixed_view::<3, 3>(3 * side, 3 * side).into_owned();
            let xc = t.transpose() * x;
            let mut s = 0.0;
            for a in 0..3 {
                for b in 0..3 {
                    let (Some(ra), Some(cb)) = (slot.eq[3 * side + a], slot.eq[3 * side + b])
                    else {
                        continue;
                    };
                    let (r, c) = if ra >= cb { (ra, cb) } else { (cb, ra) };
                    if let Some(p) = sys.pattern.position(r, c) {
                        s += xc[a] * sys.k_lin[p] * xc[b];
                    }
                }
            }
            s.max(0.0)
        };
        let (ka, auto, adj) = match prop.ka {
            Some(ka) => (ka, false, 0.0),
            None => {
                let adj = stiff(0).max(stiff(1));
                if adj.is_nan() || adj <= 0.0 {
                    diags.push(
                        Diagnostic::error(
                            "E3111",
                            format!(
                                "CGAP {}: PGAP KA is blank and neither grid has stiffness along \
                                 the gap axis to estimate it from",
                                e.id
                            ),
                        )
                        .with_span_opt(e.span)
                        .with_card("CGAP")
                        .with_help("give KA on the PGAP (about 1000 x the stiffness of the structure next to the gap)"),
                    );
                    continue;
                }
                (opts.ka_factor * adj, true, adj)
            }
        };
        let props = GapProps {
            u0: prop.u0,
            f0: prop.f0,
            ka,
            kb: prop.kb.unwrap_or(KB_DEFAULT_RATIO * ka),
            kt: prop.kt.unwrap_or(prop.mu1 * ka),
            mu1: prop.mu1,
            mu2: prop.mu2,
        };
        out.push(GapInfo {
            element: ei,
            id: e.id.0,
            nodes,
            props,
            ka_auto: auto,
            adjacent_stiffness: adj,
            frame,
        });
    }
    if diags.is_empty() {
        Ok(out)
    } else {
        Err(diags)
    }
}

/// Gap forces and tangents at one iterate.
struct GapEval {
    /// Per gap: forces on (GA, GB) in CD components, symmetric tangent in CD components,
    /// trial state, relative displacement, element-axis forces.
    f: Vec<Vector6<f64>>,
    k: Vec<Matrix6<f64>>,
    state: Vec<GapState>,
    d: Vec<[f64; 3]>,
    force: Vec<[f64; 3]>,
}

fn eval_gaps(
    gaps: &[GapInfo],
    slots: &[Slot],
    u_g: &[f64],
    committed: &[GapState],
    linear: bool,
) -> Result<GapEval, (usize, crate::elements::ElemError)> {
    let n = gaps.len();
    let mut ev = GapEval {
        f: Vec::with_capacity(n),
        k: Vec::with_capacity(n),
        state: Vec::with_capacity(n),
        d: Vec::with_capacity(n),
        force: Vec::with_capacity(n),
    };
    for (i, (g, s)) in gaps.iter().zip(slots).enumerate() {
        let ucd = Vector6::from_fn(|a, _| s.g[a].map_or(0.0, |gi| u_g[gi]));
        let ub = s.rot * ucd;
        let (ua, ubb) = ([ub[0], ub[1], ub[2]], [ub[3], ub[4], ub[5]]);
        let e = if linear {
            gapk::linear_element(&g.frame, &g.props, ua, ubb)
        } else {
            gapk::element(&g.frame, &g.props, ua, ubb, &committed[i])
        }
        .map_err(|err| (i, err))?;
        ev.f.push(s.rot.transpose() * Vector6::from_column_slice(&e.f_int));
        ev.k.push(s.rot.transpose() * e.k_sym * s.rot);
        ev.state.push(e.response.state);
        ev.d.push(e.d);
        ev.force.push(e.response.force);
    }
    Ok(ev)
}

fn rows(gaps: &[GapInfo], ev: &GapEval) -> Vec<GapRow> {
    gaps.iter()
        .enumerate()
        .map(|(i, g)| GapRow {
            element: g.id,
            status: status_name(ev.state[i].status, g.props.kt),
            axial_force: ev.force[i][0],
            lateral_force_y: ev.force[i][1],
            lateral_force_z: ev.force[i][2],
            rel_u: ev.d[i][0],
            rel_v: ev.d[i][1],
            rel_w: ev.d[i][2],
            slip_y: if ev.state[i].status == GapStatus::Open {
                0.0
            } else {
                ev.state[i].slip[0]
            },
            slip_z: if ev.state[i].status == GapStatus::Open {
                0.0
            } else {
                ev.state[i].slip[1]
            },
        })
        .collect()
}

/// Why an increment failed.
enum Failure {
    NoConvergence { flips: Vec<usize>, eps_p: f64 },
    Singular(FactorError),
    Element(usize, crate::elements::ElemError),
}

/// The evolving solution: displacement and committed gap states.
struct Stepper<'a> {
    gaps: &'a [GapInfo],
    sys: &'a Sys,
    params: NonlinearParams,
    timing: &'a mut Timing,
    /// Factor and the gap tangents it was built with.
    fac: Option<(SymmetricFactor, Vec<Matrix6<f64>>)>,
    /// Gaps frozen as linear springs in their initial state (SOL 101).
    linear: bool,
}

struct Ramp {
    p0_f: Vec<f64>,
    p1_f: Vec<f64>,
    /// K_fs u_s at the start and end values of the constrained components.
    ks0_f: Vec<f64>,
    ks1_f: Vec<f64>,
    us0_g: Vec<f64>,
    us1_g: Vec<f64>,
}

struct Converged {
    u_g: Vec<f64>,
    ev: GapEval,
    report: IncrementReport,
}

impl Stepper<'_> {
    fn tangent_factor(&mut self, ev: &GapEval) -> Result<bool, FactorError> {
        if let Some((_, k)) = &self.fac {
            if *k == ev.k {
                return Ok(false);
            }
        }
        let t0 = Instant::now();
        let mut vals = self.sys.k_lin.clone();
        for (s, k) in self.sys.slots.iter().zip(&ev.k) {
            for &(a, b, p) in &s.pos {
                vals[p] += k[(a, b)];
            }
        }
        let f = self.sys.symbolic.factor(&vals)?;
        self.timing.factor += t0.elapsed().as_secs_f64();
        self.timing.factorizations += 1;
        self.fac = Some((f, ev.k.clone()));
        Ok(true)
    }

    /// Newton iteration for load factor `t` from the converged state (`u_g`, `committed`).
    fn increment(
        &mut self,
        ramp: &Ramp,
        t: f64,
        u_start: &[f64],
        committed: &[GapState],
    ) -> Result<Converged, Failure> {
        let dofs = &self.sys.dofs;
        let nf = dofs.n_f();
        let lerp = |a: &[f64], b: &[f64]| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect()
        };
        let p_f = lerp(&ramp.p0_f, &ramp.p1_f);
        let ks_f = lerp(&ramp.ks0_f, &ramp.ks1_f);
        let us_g = lerp(&ramp.us0_g, &ramp.us1_g);
        let mut u_f = dofs.gather_f(u_start);
        let mut u_g = u_start.to_vec();
        for (g, v) in u_g.iter_mut().enumerate() {
            if let DofState::Fixed { .. } = dofs.state_g(g) {
                *v = us_g[g];
            }
        }
        let ngap = self.gaps.len();
        let mut prev: Vec<GapStatus> = committed.iter().map(|s| s.status).collect();
        let mut flips = vec![0usize; ngap];
        let mut changes = 0;
        let mut factorizations = 0;
        let mut ku = vec![0.0; nf];
        let mut last: Option<(f64, f64)> = None; // (|du|, |du . r|) of the last correction
        let mut eps_p = f64::INFINITY;
        for it in 1..=self.params.max_iter {
            self.timing.iterations += 1;
            let ev = eval_gaps(self.gaps, &self.sys.slots, &u_g, committed, self.linear)
                .map_err(|(i, e)| Failure::Element(i, e))?;
            super::lanczos::SymCsc {
                pattern: &self.sys.pattern,
                values: &self.sys.k_lin,
            }
            .mul_vec(&u_f, &mut ku);
            let mut fgap = vec![0.0; nf];
            for (s, f) in self.sys.slots.iter().zip(&ev.f) {
                for a in 0..6 {
                    if let Some(e) = s.eq[a] {
                        fgap[e] += f[a];
                    }
                }
            }
            let r: Vec<f64> = (0..nf)
                .map(|i| p_f[i] - ku[i] - ks_f[i] - fgap[i])
                .collect();
            let scale = norm(&p_f)
                .max(norm(&ku))
                .max(norm(&ks_f))
                .max(norm(&fgap))
                .max(f64::MIN_POSITIVE);
            eps_p = norm(&r) / scale;
            if !eps_p.is_finite() {
                return Err(Failure::NoConvergence { flips, eps_p });
            }
            let now: Vec<GapStatus> = ev.state.iter().map(|s| s.status).collect();
            let changed: Vec<usize> = (0..ngap).filter(|&i| now[i] != prev[i]).collect();
            for &i in &changed {
                flips[i] += 1;
            }
            changes += changed.len();
            let unorm = norm(&u_f).max(f64::MIN_POSITIVE);
            let (eps_u, eps_w) = match last {
                Some((du, w)) => (du / unorm, w / (unorm * scale)),
                None => (f64::INFINITY, f64::INFINITY),
            };
            // eps_p = 0 means exact equilibrium (e.g. a load-free increment): no correction
            // can improve it, so the U and W criteria are moot.
            let exact = eps_p <= 1e-14;
            let ok = changed.is_empty()
                && (exact
                    || (last.is_some()
                        && (!self.params.conv_u || eps_u <= self.params.eps_u)
                        && (!self.params.conv_p || eps_p <= self.params.eps_p)
                        && (!self.params.conv_w || eps_w <= self.params.eps_w)));
            if ok && (it > 1 || exact) {
                let counts = |f: fn(&GapStatus) -> bool| now.iter().filter(|s| f(s)).count();
                let report = IncrementReport {
                    subcase: 0,
                    increment: 0,
                    load_factor: t,
                    iterations: it,
                    eps_u: if eps_u.is_finite() { eps_u } else { 0.0 },
                    eps_p,
                    eps_w: if eps_w.is_finite() { eps_w } else { 0.0 },
                    state_changes: changes,
                    factorizations,
                    bisections: 0,
                    open: counts(|s| *s == GapStatus::Open),
                    closed: counts(|s| *s != GapStatus::Open),
                    slipping: counts(|s| *s == GapStatus::Slip),
                };
                return Ok(Converged { u_g, ev, report });
            }
            if self.tangent_factor(&ev).map_err(Failure::Singular)? {
                factorizations += 1;
            }
            let t2 = Instant::now();
            let Some((fac, _)) = &self.fac else {
                return Err(Failure::NoConvergence { flips, eps_p });
            };
            let du = fac.solve(&r);
            self.timing.solve += t2.elapsed().as_secs_f64();
            if du.iter().any(|v| !v.is_finite()) {
                return Err(Failure::NoConvergence { flips, eps_p });
            }
            last = Some((norm(&du), dot(&du, &r).abs()));
            for (u, d) in u_f.iter_mut().zip(&du) {
                *u += d;
            }
            for (g, v) in u_g.iter_mut().enumerate() {
                if let DofState::Free(e) = dofs.state_g(g) {
                    *v = u_f[e.idx()];
                }
            }
            prev = now;
        }
        Err(Failure::NoConvergence { flips, eps_p })
    }
}

#[allow(clippy::too_many_arguments)]
fn failure_diag(
    model: &Model,
    gaps: &[GapInfo],
    sys: &Sys,
    sc: &Subcase,
    t: f64,
    params: &NonlinearParams,
    bis: usize,
    f: Failure,
) -> Diagnostic {
    match f {
        Failure::Singular(e) => super::statics::factor_diag(model, &sys.dofs, e).with_help(
            "when gaps open the structure must still be supported: add supports or springs, \
             give the PGAP a KB (open stiffness), or check U0 so the gaps that should carry \
             load start closed",
        ),
        Failure::Element(i, e) => {
            let el = &model.elements[gaps[i].element];
            Diagnostic::error("E2401", format!("CGAP {}: {e}", el.id))
                .with_span_opt(el.span)
                .with_card("CGAP")
        }
        Failure::NoConvergence { flips, eps_p } => {
            let mut chat: Vec<(usize, usize)> = flips
                .iter()
                .enumerate()
                .filter(|(_, &n)| n >= 1)
                .map(|(i, &n)| (i, n))
                .collect();
            chat.sort_by_key(|a| std::cmp::Reverse(a.1));
            let names: Vec<String> = chat
                .iter()
                .take(10)
                .map(|&(i, n)| {
                    format!(
                        "CGAP {} ({n} state change{})",
                        gaps[i].id,
                        if n == 1 { "" } else { "s" }
                    )
                })
                .collect();
            let what = if names.is_empty() {
                "no gap changed state (the residual did not fall below the NLPARM tolerances)"
                    .to_string()
            } else {
                format!(
                    "gaps whose state kept changing (open / closed, stick / slip): {}{}",
                    names.join(", "),
                    if chat.len() > 10 {
                        format!(" and {} more", chat.len() - 10)
                    } else {
                        String::new()
                    }
                )
            };
            let span = chat
                .first()
                .and_then(|&(i, _)| model.elements[gaps[i].element].span);
            Diagnostic::error(
                "E3110",
                format!(
                    "SOL 106 subcase {} did not converge at load factor {:.4} within MAXITER = {} \
                     iterations after {} bisection(s) (relative residual {:.3e}); {what}",
                    sc.id, t, params.max_iter, bis, eps_p
                ),
            )
            .with_span_opt(span)
            .with_help(
                "try more increments (NLPARM NINC) or iterations (MAXITER); a smaller KA (PGAP) \
                 if the penalty makes the gaps stiff against the structure; a small KB so open \
                 gaps do not leave a mechanism; for friction, KT near MU1 KA and a load path \
                 that does not rely on slipping gaps alone",
            )
        }
    }
}

/// Solve the SOL 106 `subcases` in order, each continuing from the previous one's end state.
pub fn solve(
    model: &Model,
    subcases: &[Subcase],
    lib: &Library,
    opts: &Options,
) -> Result<NonlinearSolution, Vec<Diagnostic>> {
    solve_impl(model, subcases, lib, opts, false)
}

/// NLPARM of a linear solve: one increment; the second iteration confirms the first (the
/// system is linear, so one correction is exact; a third and fourth refine round-off).
const LINEAR_PARAMS: NonlinearParams = NonlinearParams {
    id: SetId(0),
    ninc: 1,
    max_iter: 4,
    eps_u: 1e-2,
    eps_p: 1e-9,
    eps_w: 1e-2,
    conv_u: false,
    conv_p: true,
    conv_w: false,
    intout: false,
};

/// Linear statics (SOL 101) of a model with CGAP elements, as NASTRAN: every gap is a linear
/// spring in its initial state ([`gapk::linear_element`]: U0 > 0 open with KB, U0 <= 0
/// closed with KA and KT; F0 and the U0 offset not applied), gaps never change state, and the
/// subcases are independent. KA blank is the automatic estimate, as in SOL 106. Results have
/// the SOL 106 shape with one increment per subcase.
pub fn solve_linear(
    model: &Model,
    subcases: &[Subcase],
    lib: &Library,
    opts: &Options,
) -> Result<NonlinearSolution, Vec<Diagnostic>> {
    solve_impl(model, subcases, lib, opts, true)
}

fn solve_impl(
    model: &Model,
    subcases: &[Subcase],
    lib: &Library,
    opts: &Options,
    linear: bool,
) -> Result<NonlinearSolution, Vec<Diagnostic>> {
    let mut timing = Timing::default();
    let touched = assembly::assemble::touched_components(model, |e| lib.touched(model, e));
    let gap_list: Vec<(usize, [NodeIdx; 2])> = model
        .elements
        .iter()
        .enumerate()
        .filter_map(|(i, e)| match &e.kind {
            ElementKind::Gap { nodes, .. } => Some((i, *nodes)),
            _ => None,
        })
        .collect();
    let mut systems: Vec<System> = Vec::new();
    let mut sys: Option<Sys> = None;
    let mut gaps: Vec<GapInfo> = Vec::new();
    let mut results = Vec::new();
    let n_g = DofMap::new(&model.ncomp()).n_g();
    let mut u_g = vec![0.0; n_g];
    let mut p_prev = vec![0.0; n_g];
    let mut states = vec![GapState::default(); gap_list.len()];
    for sc in subcases {
        if linear {
            // independent subcases: each starts from the unloaded state
            u_g.iter_mut().for_each(|v| *v = 0.0);
            p_prev.iter_mut().for_each(|v| *v = 0.0);
            states.iter_mut().for_each(|s| *s = GapState::default());
        }
        let params = match sc.nlparm {
            _ if linear => LINEAR_PARAMS,
            Some(id) => match model.nonlinear.get(&id) {
                Some(p) => *p,
                None => {
                    return Err(vec![Diagnostic::error(
                        "E2009",
                        format!("subcase {}: NLPARM {} is not defined", sc.id, id),
                    )])
                }
            },
            None => opts.default_params,
        };
        if sys.as_ref().is_none_or(|s| s.spc != sc.spc) {
            let s = build_system(model, lib, sc.spc, &touched, &gap_list, &mut timing)?;
            if gaps.is_empty() && !gap_list.is_empty() {
                gaps = resolve_gaps(model, &s, &gap_list, opts)?;
            }
            systems.push(System {
                spc: s.spc,
                dofs: s.dofs.clone(),
                constraints: s.summary.clone(),
                nnz: s.pattern.nnz(),
            });
            sys = Some(s);
        }
        let Some(sy) = sys.as_ref() else {
            continue;
        };
        let dofs = &sy.dofs;
        let p_g =
            crate::assembly::loads::load_vector(model, dofs, lib, sc.load).map_err(|d| vec![d])?;
        let us0 = assembly::assemble::fixed_part(dofs, &u_g);
        let us1 = dofs.enforced_g();
        let klin = |e: &crate::model::Element| {
            if is_gap(e) {
                Ok(None)
            } else {
                lib.stiffness(model, e)
            }
        };
        let ks = |us: &[f64]| -> Result<Vec<f64>, Vec<Diagnostic>> {
            if us.iter().all(|v| *v == 0.0) {
                return Ok(vec![0.0; dofs.n_f()]);
            }
            let y = assembly::element_action(model, dofs, us, klin)
                .map_err(|f| super::element_failures(model, f))?;
            Ok(dofs.gather_f(&y))
        };
        let ramp = Ramp {
            p0_f: dofs.gather_f(&p_prev),
            p1_f: dofs.gather_f(&p_g),
            ks0_f: ks(&us0)?,
            ks1_f: ks(&us1)?,
            us0_g: us0,
            us1_g: us1,
        };
        let mut st = Stepper {
            gaps: &gaps,
            sys: sy,
            params,
            timing: &mut timing,
            fac: None,
            linear,
        };
        let full = 1.0 / params.ninc as f64;
        let min_step = full / (1u64 << opts.max_bisections.min(52)) as f64;
        let mut step = full;
        let mut t = 0.0f64;
        let mut bis = 0usize;
        let mut good = 0usize;
        let mut incs: Vec<IncrementResult> = Vec::new();
        let mut last_ev: Option<GapEval> = None;
        while t < 1.0 - 1e-12 {
            let t1 = (t + step).min(1.0);
            // snap to the nominal increment boundaries so reports stay on k / NINC
            let k = (t1 * params.ninc as f64).round();
            let t1 = if (t1 * params.ninc as f64 - k).abs() < 1e-9 {
                k / params.ninc as f64
            } else {
                t1
            };
            match st.increment(&ramp, t1, &u_g, &states) {
                Ok(mut c) => {
                    c.report.subcase = sc.id;
                    c.report.increment = incs.len() + 1;
                    c.report.bisections = bis;
                    u_g = c.u_g;
                    states = c.ev.state.clone();
                    incs.push(IncrementResult {
                        report: c.report,
                        gaps: rows(&gaps, &c.ev),
                    });
                    last_ev = Some(c.ev);
                    t = t1;
                    bis = 0;
                    good += 1;
                    if step < full && good >= 2 {
                        step = (2.0 * step).min(full);
                        good = 0;
                    }
                }
                Err(f) => {
                    let retry = matches!(f, Failure::NoConvergence { .. });
                    // The step never falls below the nominal increment / 2^max_bisections: `bis`
                    // restarts after each success, and unbounded halving once reached steps
                    // below the ulp of t (t1 == t "converged" forever, memory growing).
                    if retry && bis < opts.max_bisections && 0.5 * step >= min_step {
                        bis += 1;
                        step *= 0.5;
                        good = 0;
                        continue;
                    }
                    // Reported as halvings of the nominal increment (the step, not this
                    // increment's count).
                    let halvings = (full / step).log2().round() as usize;
                    return Err(vec![failure_diag(
                        model, &gaps, sy, sc, t1, &params, halvings, f,
                    )]);
                }
            }
        }
        // end of subcase: reactions and residual
        let t2 = Instant::now();
        let mut f_int = assembly::element_action(model, dofs, &u_g, klin)
            .map_err(|f| super::element_failures(model, f))?;
        let ev = match last_ev {
            Some(ev) => ev,
            None => eval_gaps(&gaps, &sy.slots, &u_g, &states, linear).map_err(|(i, e)| {
                vec![failure_diag(
                    model,
                    &gaps,
                    sy,
                    sc,
                    1.0,
                    &params,
                    0,
                    Failure::Element(i, e),
                )]
            })?,
        };
        for (s, f) in sy.slots.iter().zip(&ev.f) {
            for a in 0..6 {
                if let Some(g) = s.g[a] {
                    f_int[g] += f[a];
                }
            }
        }
        let mut q_g = vec![0.0; n_g];
        let mut res: f64 = 0.0;
        // NaN-propagating maxima (as in statics): a NaN residual must not read as 0.
        let pmax = super::statics::max_abs(&p_g);
        let fmax = super::statics::max_abs(&f_int);
        for g in 0..n_g {
            match dofs.state_g(g) {
                DofState::Fixed { .. } => q_g[g] = f_int[g] - p_g[g],
                DofState::Free(_) => res = super::statics::nan_max(res, (f_int[g] - p_g[g]).abs()),
            }
        }
        let grounded = |e: &crate::model::Element| matches!(e.kind, ElementKind::Spring { dofs: [a, b], .. } if a.is_none() || b.is_none());
        let mut ground_g = vec![0.0; n_g];
        if model.elements.iter().any(grounded) {
            let y = assembly::element_action(model, dofs, &u_g, |e| {
                if grounded(e) {
                    lib.stiffness(model, e)
                } else {
                    Ok(None)
                }
            })
            .map_err(|f| super::element_failures(model, f))?;
            ground_g.iter_mut().zip(&y).for_each(|(g, y)| *g = -y);
        }
        timing.solve += t2.elapsed().as_secs_f64();
        // Checked here, where the gap solution is made, like the linear statics.
        for (code, what, g) in [
            ("E3023", "applied load", &p_g),
            ("E3022", "displacement", &u_g),
            ("E3023", "SPC force", &q_g),
        ] {
            if let Some((n, c, v)) = super::statics::first_non_finite_g(model, dofs, g) {
                return Err(vec![Diagnostic::error(
                    code,
                    format!(
                        "subcase {}: the {what} of GRID {} component {} is {v}: the gap \
                         solution overflows double precision (largest |P| {:.3e})",
                        sc.id,
                        model.node(n).id,
                        c + 1,
                        pmax
                    ),
                )
                .with_span_opt(model.node(n).span)]);
            }
        }
        results.push(NonlinearResult {
            subcase: sc.id,
            system: systems.len() - 1,
            u_g: u_g.clone(),
            p_g: p_g.clone(),
            q_g,
            ground_g,
            gaps: rows(&gaps, &ev),
            increments: incs,
            residual: res / pmax.max(fmax).max(f64::MIN_POSITIVE),
            states: states.clone(),
        });
        p_prev = p_g;
    }
    Ok(NonlinearSolution {
        systems,
        gaps,
        results,
        timing,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ids::{CoordId, ElemId, GridId};
    use crate::model::*;

    /// Grid 1 on a grounded spring k (T1), gap from grid 1 to grid 2 (fixed) along x.
    fn spring_gap(k: f64, u0: f64, ka: Option<f64>, f: f64) -> Model {
        let mut m = Model::default();
        for (i, x) in [0.0, 1.0].iter().enumerate() {
            m.nodes.push(Node {
                id: GridId(i as u32 + 1),
                x: Vector3::new(*x, 0.0, 0.0),
                cd: CoordId(0),
                frame: None,
                ps: if i == 0 { 0b111110 } else { 0 },
                ncomp: 6,
                span: None,
            });
            m.node_of.insert(GridId(i as u32 + 1), NodeIdx(i as u32));
        }
        m.elements.push(Element {
            id: ElemId(1),
            card: "CELAS2",
            kind: ElementKind::Spring {
                dofs: [Some((NodeIdx(0), 0)), None],
                k,
                ge: 0.0,
                s: 0.0,
            },
            span: None,
        });
        m.elements.push(Element {
            id: ElemId(10),
            card: "CGAP",
            kind: ElementKind::Gap {
                nodes: [NodeIdx(0), NodeIdx(1)],
                prop: GapProperty {
                    u0,
                    f0: 0.0,
                    ka,
                    kb: Some(0.0),
                    kt: Some(0.0),
                    mu1: 0.0,
                    mu2: 0.0,
                },
                v: Vector3::new(0.0, 1.0, 0.0),
                x_axis: None,
            },
            span: None,
        });
        m.spc_sets.insert(
            SetId(1),
            (0..6)
                .map(|c| SpcEntry {
                    node: NodeIdx(1),
                    comp: c,
                    value: 0.0,
                })
                .collect(),
        );
        let mut ls = LoadSet::default();
        ls.nodal.push(NodalLoad {
            node: NodeIdx(0),
            fm: [f, 0.0, 0.0, 0.0, 0.0, 0.0],
        });
        m.load_sets.insert(SetId(2), ls);
        m.subcases.push(Subcase {
            id: 1,
            label: String::new(),
            load: Some(SetId(2)),
            spc: Some(SetId(1)),
            method: None,
            nlparm: None,
            output: OutputRequests::default(),
        });
        m
    }

    #[test]
    fn cgap_106_closed_form() {
        // u1 = U0 + (F - k U0) / (k + KA) (the peer deck's header)
        let m = spring_gap(1000.0, 0.05, Some(1e6), 100.0);
        let sol = solve(
            &m,
            &m.subcases,
            &Library::for_model(&m),
            &Options::default(),
        )
        .unwrap();
        let r = &sol.results[0];
        let want = 0.05 + (100.0 - 1000.0 * 0.05) / (1000.0 + 1e6);
        assert!((r.u_g[0] - want).abs() < 1e-12, "{} vs {want}", r.u_g[0]);
        assert!((r.gaps[0].axial_force - 1e6 * (want - 0.05)).abs() < 1e-6);
        assert_eq!(r.gaps[0].status, "closed");
        assert_eq!(r.increments.len(), 10);
        // the spring reaction plus the SPC force at grid 2 balance the load
        let q: f64 = r.q_g[6] + r.ground_g[0];
        assert!((q + 100.0).abs() < 1e-9, "{q}");
    }

    #[test]
    fn automatic_ka_is_1000_times_the_adjacent_stiffness() {
        let m = spring_gap(1000.0, 0.05, None, 100.0);
        let sol = solve(
            &m,
            &m.subcases,
            &Library::for_model(&m),
            &Options::default(),
        )
        .unwrap();
        assert!(sol.gaps[0].ka_auto);
        assert!((sol.gaps[0].props.ka - 1e6).abs() < 1e-6);
    }
}
