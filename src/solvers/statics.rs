//! Linear statics (SOL 101): one pattern, one symbolic and one numeric factorization per
//! distinct SPC set, reused by every subcase (load case) that shares it.
//!
//! Per subcase: P_f = P_g,f - (K u_s)_f for enforced displacements u_s, K_ff u_f = P_f, then
//! u_g = (u_f, u_s); SPC forces q_s = (K u_g)_s - P_g,s computed element by element, so no K_fs
//! or K_ss is stored.

use crate::assembly::{self, Library, Pattern};
use crate::diag::Diagnostic;
use crate::ids::NodeIdx;
use crate::ids::SetId;
use crate::model::constraints::{self, ConstraintSummary};
use crate::model::{DofMap, Model, Subcase};
use crate::solvers::factor::{self, FactorError, SymmetricFactor};
use std::time::Instant;

/// Results of one static subcase in the G set (grid CD frames).
#[derive(Clone, Debug)]
pub struct StaticResult {
    pub subcase: u32,
    /// Index into [`StaticSolution::systems`].
    pub system: usize,
    pub u_g: Vec<f64>,
    /// Applied loads.
    pub p_g: Vec<f64>,
    /// Constraint forces (non-zero only at constrained components).
    pub q_g: Vec<f64>,
    /// Forces that grounded elements (CELAS with one end grounded) exert on the grids: with
    /// `q_g` the complete set of reactions.
    pub ground_g: Vec<f64>,
    /// max |K u - P| over free equations relative to max |P|.
    pub residual: f64,
}

/// One constrained system (one SPC set).
#[derive(Clone, Debug)]
pub struct System {
    pub spc: Option<SetId>,
    pub dofs: DofMap,
    pub constraints: ConstraintSummary,
    pub nnz: usize,
}

/// Timings [s].
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Timing {
    pub assemble: f64,
    pub factor: f64,
    pub solve: f64,
}

#[derive(Clone, Debug)]
pub struct StaticSolution {
    pub systems: Vec<System>,
    pub results: Vec<StaticResult>,
    pub timing: Timing,
    /// Warnings found while solving (W3003 stiffness-diagonal spread).
    pub warnings: Vec<Diagnostic>,
}

/// Largest-to-smallest diagonal stiffness ratio above which W3003 warns: with ~16 digits
/// of double precision, a ratio of 1e14 leaves ~2 significant digits in the soft equations.
pub const DIAGONAL_RATIO_WARN: f64 = 1e14;

/// Solve all `subcases` of `model`. Errors are diagnostics ready to print (singular stiffness
/// names the GRID and component, failing elements name their id).
pub fn solve(
    model: &Model,
    subcases: &[Subcase],
    lib: &Library,
) -> Result<StaticSolution, Vec<Diagnostic>> {
    let touched = assembly::assemble::touched_components(model, |e| lib.touched(model, e));
    let mut spc_sets: Vec<Option<SetId>> = subcases.iter().map(|s| s.spc).collect();
    spc_sets.sort();
    spc_sets.dedup();
    let mut timing = Timing::default();
    let mut systems = Vec::new();
    let mut results = Vec::new();
    let mut warnings = Vec::new();
    for spc in spc_sets {
        let (dofs, summary, diags) = constraints::dof_map(model, spc, &touched);
        if diags.iter().any(Diagnostic::is_error) {
            return Err(diags);
        }
        let t0 = Instant::now();
        let pattern = Pattern::build(model, &dofs);
        let kvals = assembly::assemble(model, &dofs, &pattern, |e| lib.stiffness(model, e))
            .map_err(|f| super::element_failures(model, f))?;
        timing.assemble += t0.elapsed().as_secs_f64();
        if kvals.iter().any(|v| !v.is_finite()) {
            return Err(vec![non_finite_stiffness(model, lib)]);
        }
        let diag = diagonal_extremes(&pattern, &kvals);
        if let Some(w) = diag.and_then(|d| diagonal_ratio_warning(model, &dofs, d)) {
            warnings.push(w);
        }
        let t1 = Instant::now();
        let fac = SymmetricFactor::new(&pattern, &kvals)
            .map_err(|e| vec![factor_diag(model, &dofs, e)])?;
        timing.factor += t1.elapsed().as_secs_f64();
        let sys = systems.len();
        for sc in subcases.iter().filter(|s| s.spc == spc) {
            let t2 = Instant::now();
            let p_g = crate::assembly::loads::load_vector(model, &dofs, lib, sc.load)
                .map_err(|d| vec![d])?;
            if let Some((n, c, v)) = first_non_finite_g(model, &dofs, &p_g) {
                return Err(vec![Diagnostic::error(
                    "E3020",
                    format!(
                        "subcase {}: the applied load at GRID {} component {} is {v}: the load \
                         data overflow double precision",
                        sc.id,
                        model.node(n).id,
                        c + 1
                    ),
                )
                .with_span_opt(model.node(n).span)
                .with_help(
                    "FORCE/MOMENT magnitudes times their direction, LOAD scale factors, \
                     pressures and GRAV accelerations multiply: keep each product below ~1e150",
                )]);
            }
            let u_s = dofs.enforced_g();
            let mut rhs = dofs.gather_f(&p_g);
            if u_s.iter().any(|v| *v != 0.0) {
                let y = assembly::element_action(model, &dofs, &u_s, |e| lib.stiffness(model, e))
                    .map_err(|f| super::element_failures(model, f))?;
                let yf = dofs.gather_f(&y);
                rhs.iter_mut().zip(&yf).for_each(|(r, y)| *r -= y);
            }
            let u_f = fac.solve(&rhs);
            let u_g = dofs.expand_g(&u_f);
            if let Some((n, c, v)) = first_non_finite_g(model, &dofs, &u_g) {
                return Err(vec![non_finite_solution(
                    model,
                    &dofs,
                    sc.id,
                    &p_g,
                    &u_s,
                    &u_g,
                    diag,
                    (n, c, v),
                )]);
            }
            let f_int = assembly::element_action(model, &dofs, &u_g, |e| lib.stiffness(model, e))
                .map_err(|f| super::element_failures(model, f))?;
            let mut q_g = vec![0.0; dofs.n_g()];
            let mut res: f64 = 0.0;
            let pmax = max_abs(&p_g);
            let fmax = max_abs(&f_int);
            for g in 0..dofs.n_g() {
                match dofs.state_g(g) {
                    crate::model::DofState::Fixed { .. } => q_g[g] = f_int[g] - p_g[g],
                    crate::model::DofState::Free(_) => {
                        res = nan_max(res, (f_int[g] - p_g[g]).abs())
                    }
                }
            }
            if let Some((n, c, v)) = first_non_finite_g(model, &dofs, &q_g) {
                return Err(vec![non_finite_recovered(
                    model,
                    sc.id,
                    "the SPC force",
                    n,
                    c,
                    v,
                    max_abs(&u_g),
                )]);
            }
            let grounded = |e: &crate::model::Element| matches!(e.kind, crate::model::ElementKind::Spring { dofs: [a, b], .. } if a.is_none() || b.is_none());
            let mut ground_g = vec![0.0; dofs.n_g()];
            if model.elements.iter().any(grounded) {
                let y = assembly::element_action(model, &dofs, &u_g, |e| {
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
            if let Some((n, c, v)) = first_non_finite_g(model, &dofs, &ground_g) {
                return Err(vec![non_finite_recovered(
                    model,
                    sc.id,
                    "the grounded-spring reaction",
                    n,
                    c,
                    v,
                    max_abs(&u_g),
                )]);
            }
            let residual = res / nan_max(pmax, fmax).max(f64::MIN_POSITIVE);
            if !residual.is_finite() {
                return Err(vec![Diagnostic::error(
                    "E3023",
                    format!(
                        "subcase {}: the equilibrium residual is {residual} (max |P| = {pmax:e}, \
                         max |K u| = {fmax:e}): the solution cannot be checked",
                        sc.id
                    ),
                )]);
            }
            results.push(StaticResult {
                ground_g,
                subcase: sc.id,
                system: sys,
                u_g,
                p_g,
                q_g,
                residual,
            });
        }
        systems.push(System {
            spc,
            dofs,
            constraints: summary,
            nnz: pattern.nnz(),
        });
    }
    results.sort_by_key(|r| {
        subcases
            .iter()
            .position(|s| s.id == r.subcase)
            .unwrap_or(usize::MAX)
    });
    Ok(StaticSolution {
        systems,
        results,
        timing,
        warnings,
    })
}

/// max of two values that propagates NaN (`f64::max` returns the other operand, so a NaN
/// residual would read as 0).
pub fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// max |v_i|, NaN if any entry is NaN.
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| nan_max(a, x.abs()))
}

/// The first non-finite component of a G-set vector: (node, 0-based component, value).
pub fn first_non_finite_g(model: &Model, dofs: &DofMap, g: &[f64]) -> Option<(NodeIdx, u8, f64)> {
    if g.iter().all(|v| v.is_finite()) {
        return None;
    }
    (0..model.nodes.len()).find_map(|i| {
        let n = NodeIdx(i as u32);
        (0..dofs.ncomp(n)).find_map(|c| {
            let v = g[dofs.g_index(n, c)?];
            (!v.is_finite()).then_some((n, c, v))
        })
    })
}

/// One end of the stiffness diagonal: free equation and value.
pub type DiagEntry = (usize, f64);

/// Smallest and largest positive diagonal of K_ff (None when no diagonal is positive).
pub fn diagonal_extremes(pattern: &Pattern, kvals: &[f64]) -> Option<(DiagEntry, DiagEntry)> {
    let mut lo: Option<DiagEntry> = None;
    let mut hi: Option<DiagEntry> = None;
    for col in 0..pattern.n() {
        let d = kvals[pattern.diag_position(col)].abs();
        if d <= 0.0 || !d.is_finite() {
            continue;
        }
        if lo.is_none_or(|(_, v)| d < v) {
            lo = Some((col, d));
        }
        if hi.is_none_or(|(_, v)| d > v) {
            hi = Some((col, d));
        }
    }
    lo.zip(hi)
}

/// W3003 when the diagonal stiffness spans more than [`DIAGONAL_RATIO_WARN`].
fn diagonal_ratio_warning(
    model: &Model,
    dofs: &DofMap,
    ((lo_eq, lo), (hi_eq, hi)): (DiagEntry, DiagEntry),
) -> Option<Diagnostic> {
    let ratio = hi / lo;
    (ratio > DIAGONAL_RATIO_WARN).then(|| {
        Diagnostic::warning(
            "W3003",
            format!(
                "the diagonal stiffness spans a ratio of {ratio:.3e}: {lo:.3e} at {} to {hi:.3e} \
                 at {}; double precision leaves about {:.0} significant digit(s) in the soft \
                 equations",
                super::equation_location(model, dofs, lo_eq).0,
                super::equation_location(model, dofs, hi_eq).0,
                (16.0 - ratio.log10()).max(0.0)
            ),
        )
        .with_span_opt(super::equation_location(model, dofs, lo_eq).1)
        .with_help(
            "check the units and magnitudes of moduli, spring and gap stiffnesses near the two \
             grids (a penalty stiffness 1e8 x the structure's is usually enough)",
        )
    })
}

/// E3021 naming the first element whose stiffness matrix holds a non-finite entry.
fn non_finite_stiffness(model: &Model, lib: &Library) -> Diagnostic {
    let bad = model.elements.iter().find(
        |e| matches!(lib.stiffness(model, e), Ok(Some(em)) if em.m.iter().any(|v| !v.is_finite())),
    );
    match bad {
        Some(e) => Diagnostic::error(
            "E3021",
            format!(
                "{} {}: the element stiffness matrix has a non-finite entry: its moduli, \
                 section data or coordinates overflow double precision",
                e.card, e.id
            ),
        )
        .with_span_opt(e.span)
        .with_card(e.card),
        None => Diagnostic::error(
            "E3021",
            "the assembled stiffness matrix has a non-finite entry: the sum of element \
             stiffnesses overflows double precision",
        ),
    }
    .with_help("keep moduli, stiffnesses, section data and coordinates below ~1e150")
}

/// E3022: a non-finite displacement, with the load, enforced-displacement and stiffness
/// magnitudes that explain it.
#[allow(clippy::too_many_arguments)]
fn non_finite_solution(
    model: &Model,
    dofs: &DofMap,
    subcase: u32,
    p_g: &[f64],
    u_s: &[f64],
    u_g: &[f64],
    diag: Option<(DiagEntry, DiagEntry)>,
    (n, c, v): (NodeIdx, u8, f64),
) -> Diagnostic {
    let count = u_g.iter().filter(|x| !x.is_finite()).count();
    let mut d = Diagnostic::error(
        "E3022",
        format!(
            "subcase {subcase}: the displacement of GRID {} component {} is {v} ({count} of {} \
             components are not finite): the solution overflows double precision",
            model.node(n).id,
            c + 1,
            u_g.len()
        ),
    )
    .with_span_opt(model.node(n).span);
    let largest = |g: &[f64]| -> Option<(String, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (k, x) in g.iter().enumerate() {
            if best.is_none_or(|(_, b)| x.abs() > b) && x.abs() > 0.0 {
                best = Some((k, x.abs()));
            }
        }
        let (k, x) = best?;
        let at = (0..model.nodes.len()).find_map(|i| {
            let nd = NodeIdx(i as u32);
            (0..dofs.ncomp(nd))
                .find(|&cc| dofs.g_index(nd, cc) == Some(k))
                .map(|cc| format!("GRID {} component {}", model.node(nd).id, cc + 1))
        })?;
        Some((at, x))
    };
    if let Some((at, x)) = largest(p_g) {
        d = d.with_note(format!("largest applied load |P| = {x:.3e} at {at}"));
    }
    if let Some((at, x)) = largest(u_s) {
        d = d.with_note(format!("largest enforced displacement {x:.3e} at {at}"));
    }
    if let Some(((le, lo), (he, hi))) = diag {
        d = d.with_note(format!(
            "stiffness diagonal from {lo:.3e} at {} to {hi:.3e} at {} (ratio {:.3e})",
            super::equation_location(model, dofs, le).0,
            super::equation_location(model, dofs, he).0,
            hi / lo
        ));
    }
    d.with_help(
        "a load divided by a near-zero stiffness exceeds 1.8e308: check the stiffness and load \
         magnitudes (and their units) at the grids named",
    )
}

/// E3023: a recovered grid quantity (SPC force, reaction) that is not finite.
fn non_finite_recovered(
    model: &Model,
    subcase: u32,
    what: &str,
    n: NodeIdx,
    c: u8,
    v: f64,
    umax: f64,
) -> Diagnostic {
    Diagnostic::error(
        "E3023",
        format!(
            "subcase {subcase}: {what} at GRID {} component {} is {v} (largest displacement \
             {umax:.3e}): stiffness times displacement overflows double precision",
            model.node(n).id,
            c + 1
        ),
    )
    .with_span_opt(model.node(n).span)
}

/// Turn a factorization failure into a diagnostic naming the GRID and component.
pub fn factor_diag(model: &Model, dofs: &DofMap, e: FactorError) -> Diagnostic {
    match e {
        FactorError::NotPositiveDefinite { equation } => {
            let (what, span) = super::equation_location(model, dofs, equation);
            let help = match dofs.node_of_eq(equation) {
                Some((_, c)) => {
                    if c >= 3 {
                        "a rotation without stiffness: grids connected only to solids need SPC on 456 (or PARAM,AUTOSPC,YES); otherwise look for a mechanism"
                    } else {
                        "the structure can move without resistance here: add supports (SPC) against rigid-body motion, or check for a mechanism (released pin flags, a disconnected part)"
                    }
                }
                None => "check the constraints",
            };
            Diagnostic::error(
                "E3001",
                format!("stiffness matrix is singular (not positive definite) at {what}"),
            )
            .with_span_opt(span)
            .with_help(help)
        }
        FactorError::Other(msg) => {
            Diagnostic::error("E3009", format!("factorization failed: {msg}"))
        }
    }
}

#[doc(hidden)]
pub use factor::SymmetricFactor as _Factor;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ids::{ElemId, GridId, NodeIdx};
    use crate::model::*;
    use nalgebra::Vector3;

    fn chain(n: usize, k: f64, f: f64) -> Model {
        let mut m = Model::default();
        for i in 0..n {
            m.nodes.push(Node {
                id: GridId(i as u32 + 1),
                x: Vector3::new(i as f64, 0.0, 0.0),
                cd: crate::ids::CoordId(0),
                frame: None,
                ps: 0,
                ncomp: 6,
                span: None,
            });
            m.node_of.insert(GridId(i as u32 + 1), NodeIdx(i as u32));
        }
        for i in 0..n - 1 {
            m.elements.push(Element {
                id: ElemId(i as u32 + 1),
                card: "CELAS2",
                kind: ElementKind::Spring {
                    dofs: [
                        Some((NodeIdx(i as u32), 0)),
                        Some((NodeIdx(i as u32 + 1), 0)),
                    ],
                    k,
                    ge: 0.0,
                    s: 0.0,
                },
                span: None,
            });
        }
        m.spc_sets.insert(
            SetId(1),
            vec![SpcEntry {
                node: NodeIdx(0),
                comp: 0,
                value: 0.0,
            }],
        );
        let mut ls = LoadSet::default();
        ls.nodal.push(NodalLoad {
            node: NodeIdx(n as u32 - 1),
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
    fn spring_chain_series_flexibility() {
        // n-1 springs in series: tip displacement F (n-1) / k; reaction -F.
        let m = chain(11, 1000.0, 5.0);
        let sol = solve(&m, &m.subcases, &Library::for_model(&m)).unwrap();
        let r = &sol.results[0];
        let d = &sol.systems[0].dofs;
        let tip = r.u_g[d.g_index(NodeIdx(10), 0).unwrap()];
        assert!((tip - 5.0 * 10.0 / 1000.0).abs() < 1e-12 * tip.abs());
        let q = r.q_g[d.g_index(NodeIdx(0), 0).unwrap()];
        assert!((q + 5.0).abs() < 1e-9 * 5.0, "reaction {q}");
        assert_eq!(sol.systems[0].constraints.auto, 11 * 5);
    }

    #[test]
    fn unsupported_chain_names_the_grid() {
        let mut m = chain(3, 1000.0, 5.0);
        m.spc_sets.clear();
        let err = solve(&m, &m.subcases, &Library::for_model(&m)).unwrap_err();
        assert_eq!(err[0].code, "E3001");
        assert!(err[0].message.contains("component 1"), "{}", err[0].message);
    }
}
