//! Normal modes (SOL 103): EIGRL request -> shift-invert block Lanczos ([`super::lanczos`])
//! with a Sturm check, normalisation (NORM = MASS or MAX), generalized mass and stiffness and
//! residuals per mode.
//!
//! Two entry points:
//! * [`solve`] / [`solve_with`]: plain matrices (lower-triangle values of K and M on one
//!   [`Pattern`]), for any module that assembles its own K and M;
//! * [`solve_model`]: a [`Model`] subcase (SPC set, METHOD -> EIGRL), with K and M assembled
//!   through [`Library`] (COUPMASS, WTMASS) and shapes expanded to the G set.
//!
//! Units: eigenvalues lambda = omega^2 [rad^2/s^2 in consistent units], radians = omega
//! [rad/s], cycles = f [Hz].

use super::factor::{FactorError, SymbolicFactor};
use super::lanczos::{self, EigenError, EigenStats, LanczosParams, SturmCheck, SymCsc, Window};
use crate::assembly::{self, Library, Pattern};
use crate::diag::Diagnostic;
use crate::model::constraints::{self, ConstraintSummary};
use crate::model::{DofMap, Model, Subcase};
use faer::Mat;
use std::f64::consts::PI;
use std::time::Instant;

/// Eigenvector normalisation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Norm {
    /// Unit generalized mass x^T M x = 1.
    #[default]
    Mass,
    /// Largest component (in magnitude, over the free set) = +1.
    Max,
}

/// What to compute (the EIGRL fields).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeRequest {
    /// Lower frequency [Hz]; None or <= 0: from the lowest (rigid-body modes included).
    pub v1_hz: Option<f64>,
    /// Upper frequency [Hz].
    pub v2_hz: Option<f64>,
    /// Number of roots wanted (the lowest in the range).
    pub nd: Option<usize>,
    pub norm: Norm,
    pub params: LanczosParams,
}

impl ModeRequest {
    /// The lowest `nd` modes, mass normalised.
    pub fn lowest(nd: usize) -> Self {
        ModeRequest {
            v1_hz: None,
            v2_hz: None,
            nd: Some(nd),
            norm: Norm::Mass,
            params: LanczosParams::default(),
        }
    }

    /// All modes with f in [v1, v2] Hz.
    pub fn range(v1_hz: f64, v2_hz: f64) -> Self {
        ModeRequest {
            v1_hz: Some(v1_hz),
            v2_hz: Some(v2_hz),
            nd: None,
            norm: Norm::Mass,
            params: LanczosParams::default(),
        }
    }

    /// From a model's EIGRL.
    pub fn from_eigrl(e: &crate::model::EigenRequest) -> Self {
        ModeRequest {
            v1_hz: e.v1,
            v2_hz: e.v2,
            nd: e.nd.filter(|n| *n > 0),
            norm: if e.norm_mass { Norm::Mass } else { Norm::Max },
            params: LanczosParams::default(),
        }
    }

    fn window(&self) -> Window {
        let lam = |f: f64| (2.0 * PI * f).powi(2);
        Window {
            lo: self.v1_hz.filter(|v| *v > 0.0).map(lam),
            hi: self.v2_hz.map(|v| if v > 0.0 { lam(v) } else { 0.0 }),
            count: self.nd,
        }
    }
}

/// Timings [s].
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ModeTiming {
    /// Ordering and symbolic factorization.
    pub analyse: f64,
    /// All numeric factorizations (operators and Sturm counts).
    pub factor: f64,
    /// Lanczos iterations (solves, orthogonalisation, projected problems).
    pub iterate: f64,
    /// Normalisation, generalized mass/stiffness, residuals.
    pub post: f64,
}

/// Normal modes on the free set.
#[derive(Clone, Debug)]
pub struct Modes {
    /// lambda = omega^2, ascending.
    pub eigenvalues: Vec<f64>,
    /// Shapes (free set x modes), normalised per [`Norm`].
    pub shapes: Mat<f64>,
    pub generalized_mass: Vec<f64>,
    pub generalized_stiffness: Vec<f64>,
    /// ||K x - lambda M x|| / ||K x|| per mode (rigid-body modes, |lambda| <= 1e-8 of the
    /// largest found, where K x is round-off: relative to max_i K_ii ||x||).
    pub residuals: Vec<f64>,
    pub sturm: SturmCheck,
    pub stats: EigenStats,
    pub shifts: Vec<f64>,
    pub timing: ModeTiming,
    /// Nonzeros of L.
    pub nnz_l: usize,
    /// Free-set equations held at zero as massless mechanisms (K x = M x = 0 along them; see
    /// `lanczos::massless_mechanisms`); their components are 0 in every shape.
    pub mechanisms: Vec<usize>,
}

impl Modes {
    pub fn len(&self) -> usize {
        self.eigenvalues.len()
    }
    pub fn is_empty(&self) -> bool {
        self.eigenvalues.is_empty()
    }
    /// omega [rad/s] (0 for round-off negative eigenvalues).
    pub fn radians(&self, i: usize) -> f64 {
        self.eigenvalues[i].max(0.0).sqrt()
    }
    /// f [Hz].
    pub fn frequency_hz(&self, i: usize) -> f64 {
        self.radians(i) / (2.0 * PI)
    }
    pub fn frequencies_hz(&self) -> Vec<f64> {
        (0..self.len()).map(|i| self.frequency_hz(i)).collect()
    }
    /// Shape `i` on the free set.
    pub fn shape(&self, i: usize) -> Vec<f64> {
        (0..self.shapes.nrows())
            .map(|r| self.shapes[(r, i)])
            .collect()
    }
    /// Number of modes below `fraction` x the first mode above it by a factor of 1e3 in
    /// frequency, i.e. rigid-body modes: eigenvalues with |lambda| < 1e-6 lambda_elastic.
    pub fn rigid_body_count(&self) -> usize {
        let top = self.eigenvalues.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        self.eigenvalues
            .iter()
            .filter(|v| v.abs() <= 1e-8 * top.max(f64::MIN_POSITIVE))
            .count()
    }
}

/// Why a modal solve failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModesError {
    #[error("{0}")]
    Eigen(#[from] EigenError),
    #[error("symbolic analysis failed: {0}")]
    Analyse(FactorError),
}

/// Solve with a fresh symbolic analysis of `pattern`.
pub fn solve(
    pattern: &Pattern,
    k_values: &[f64],
    m_values: &[f64],
    request: &ModeRequest,
) -> Result<Modes, ModesError> {
    let t0 = Instant::now();
    let symbolic = SymbolicFactor::analyze(pattern).map_err(ModesError::Analyse)?;
    let analyse = t0.elapsed().as_secs_f64();
    let mut m = solve_with(&symbolic, pattern, k_values, m_values, request)?;
    m.timing.analyse = analyse;
    Ok(m)
}

/// Solve reusing a symbolic analysis of `pattern` (K, M and K - sigma M share it).
pub fn solve_with(
    symbolic: &SymbolicFactor,
    pattern: &Pattern,
    k_values: &[f64],
    m_values: &[f64],
    request: &ModeRequest,
) -> Result<Modes, ModesError> {
    let k = SymCsc {
        pattern,
        values: k_values,
    };
    let m = SymCsc {
        pattern,
        values: m_values,
    };
    let sol = lanczos::solve(symbolic, k, m, request.window(), &request.params)?;
    let t0 = Instant::now();
    let n = pattern.n();
    let nm = sol.values.len();
    let mut shapes = sol.vectors;
    let kscale = k.diagonal().iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut eigenvalues = Vec::with_capacity(nm);
    let mut gm = Vec::with_capacity(nm);
    let mut gk = Vec::with_capacity(nm);
    let mut res: Vec<(f64, f64, f64)> = Vec::with_capacity(nm);
    // Deterministic sign (largest component positive), then the requested scale; M X and
    // K X as two blocked products over all modes (scaling commutes with them).
    let mut xs: Vec<f64> = Vec::with_capacity(n * nm);
    for c in 0..nm {
        xs.extend(shapes.col(c).iter().copied());
    }
    let mut mxs = vec![0.0; n * nm];
    let mut kxs = vec![0.0; n * nm];
    m.mul_block(&xs, &mut mxs);
    k.mul_block(&xs, &mut kxs);
    for c in 0..nm {
        let r = c * n..(c + 1) * n;
        let (x, mx, kx) = (&mut xs[r.clone()], &mut mxs[r.clone()], &mut kxs[r]);
        let vmax = x
            .iter()
            .fold(0.0f64, |a, v| if v.abs() > a.abs() { *v } else { a });
        let mass = x.iter().zip(mx.iter()).map(|(a, b)| a * b).sum::<f64>();
        let scale = match request.norm {
            Norm::Mass => vmax.signum() / mass.max(f64::MIN_POSITIVE).sqrt(),
            Norm::Max => 1.0 / if vmax != 0.0 { vmax } else { 1.0 },
        };
        x.iter_mut().for_each(|v| *v *= scale);
        mx.iter_mut().for_each(|v| *v *= scale);
        kx.iter_mut().for_each(|v| *v *= scale);
        let xm = x.iter().zip(mx.iter()).map(|(a, b)| a * b).sum::<f64>();
        let xk = x.iter().zip(kx.iter()).map(|(a, b)| a * b).sum::<f64>();
        // Rayleigh quotient: the best eigenvalue for this vector (error ~ residual^2).
        let lam = if xm > 0.0 { xk / xm } else { sol.values[c] };
        let r = kx
            .iter()
            .zip(mx.iter())
            .map(|(a, b)| (a - lam * b).powi(2))
            .sum::<f64>()
            .sqrt();
        let kxn = kx.iter().map(|v| v * v).sum::<f64>().sqrt();
        let xn = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        res.push((r, kxn, kscale * xn));
        eigenvalues.push(lam);
        gm.push(xm);
        gk.push(xk);
        for (r, v) in x.iter().enumerate() {
            shapes[(r, c)] = *v;
        }
    }
    // Rigid-body modes (|lambda| <= 1e-8 of the largest found): K x is round-off, so their
    // residual is relative to ||K|| ||x|| (max_i K_ii as the norm) instead of ||K x||.
    let top = eigenvalues.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let res: Vec<f64> = res
        .iter()
        .zip(&eigenvalues)
        .map(|(&(r, kxn, kx_bound), lam)| {
            let d = if lam.abs() <= 1e-8 * top {
                kx_bound
            } else {
                kxn
            };
            r / d.max(f64::MIN_POSITIVE)
        })
        .collect();
    let post = t0.elapsed().as_secs_f64();
    Ok(Modes {
        eigenvalues,
        shapes,
        generalized_mass: gm,
        generalized_stiffness: gk,
        residuals: res,
        sturm: sol.sturm,
        stats: sol.stats,
        shifts: sol.shifts,
        timing: ModeTiming {
            analyse: 0.0,
            factor: sol.stats.factor_s,
            iterate: sol.stats.iterate_s,
            post,
        },
        nnz_l: symbolic.nnz_l(),
        mechanisms: sol.mechanisms,
    })
}

/// A model's normal modes with the constrained system they belong to.
#[derive(Clone, Debug)]
pub struct ModalSolution {
    pub subcase: u32,
    pub dofs: DofMap,
    pub constraints: ConstraintSummary,
    /// Stored nonzeros of the lower-triangle pattern.
    pub nnz: usize,
    pub modes: Modes,
    /// Mode shapes in the G set (grid CD frames), one vector per mode.
    pub shapes_g: Vec<Vec<f64>>,
    /// Assembly of K and M [s].
    pub assemble_s: f64,
    pub request: ModeRequest,
    /// Warnings of the solve (W3105: massless mechanisms held), for the caller to report.
    pub warnings: Vec<Diagnostic>,
}

/// Normal modes of one subcase: its SPC set and METHOD (EIGRL). Diagnostics name the
/// subcase and the missing card.
pub fn solve_model(
    model: &Model,
    subcase: &Subcase,
    lib: &Library,
) -> Result<ModalSolution, Vec<Diagnostic>> {
    let request = match subcase.method {
        Some(sid) => match model.eigen.get(&sid) {
            Some(e) => ModeRequest::from_eigrl(e),
            None => {
                return Err(vec![Diagnostic::error(
                    "E3101",
                    format!(
                        "subcase {}: METHOD = {} selects no EIGRL card",
                        subcase.id, sid.0
                    ),
                )])
            }
        },
        None => {
            return Err(vec![Diagnostic::error(
                "E3101",
                format!(
                    "subcase {}: SOL 103 needs METHOD = <EIGRL id> in case control",
                    subcase.id
                ),
            )
            .with_help(
                "add METHOD = 10 above or in the subcase and an EIGRL,10,,,<ND> card",
            )])
        }
    };
    solve_model_with(model, subcase, lib, &request)
}

/// As [`solve_model`] with an explicit request (ignores METHOD).
pub fn solve_model_with(
    model: &Model,
    subcase: &Subcase,
    lib: &Library,
    request: &ModeRequest,
) -> Result<ModalSolution, Vec<Diagnostic>> {
    if request.nd.is_none() && request.v2_hz.is_none() {
        return Err(vec![Diagnostic::error(
            "E3101",
            format!(
                "subcase {}: EIGRL gives neither ND nor V2: the number of modes is unbounded",
                subcase.id
            ),
        )]);
    }
    let touched = assembly::assemble::touched_components(model, |e| lib.touched(model, e));
    let (dofs, summary, diags) = constraints::dof_map(model, subcase.spc, &touched);
    if diags.iter().any(Diagnostic::is_error) {
        return Err(diags);
    }
    let t0 = Instant::now();
    let pattern = Pattern::build(model, &dofs);
    // The ordering needs only the pattern: METIS runs on one thread while K and M are
    // assembled on the other (15^3 cube: analyse 47 ms, assembly 49 ms, now side by side).
    let (analysed, assembled) = rayon::join(
        || {
            let t = Instant::now();
            (SymbolicFactor::analyze(&pattern), t.elapsed().as_secs_f64())
        },
        || {
            let kv = assembly::assemble(model, &dofs, &pattern, |e| lib.stiffness(model, e))?;
            let mv = assembly::assemble(model, &dofs, &pattern, |e| lib.mass(model, e))?;
            Ok((kv, mv, t0.elapsed().as_secs_f64()))
        },
    );
    let (kv, mv, assemble_s) = assembled.map_err(|f| super::element_failures(model, f))?;
    let (symbolic, analyse_s) = analysed;
    let modes = symbolic
        .map_err(ModesError::Analyse)
        .and_then(|symbolic| solve_with(&symbolic, &pattern, &kv, &mv, request))
        .map(|mut m| {
            m.timing.analyse = analyse_s;
            m
        })
        .map_err(|e| vec![modes_diag(model, &dofs, subcase, e)])?;
    let warnings = mechanism_warning(model, &dofs, subcase, &modes.mechanisms)
        .into_iter()
        .collect();
    // Constrained components are 0 in a mode shape (enforced SPC values do not apply).
    let shapes_g = (0..modes.len())
        .map(|i| {
            let f = modes.shape(i);
            (0..dofs.n_g())
                .map(|g| match dofs.state_g(g) {
                    crate::model::DofState::Free(e) => f[e.idx()],
                    crate::model::DofState::Fixed { .. } => 0.0,
                })
                .collect()
        })
        .collect();
    Ok(ModalSolution {
        subcase: subcase.id,
        nnz: pattern.nnz(),
        dofs,
        constraints: summary,
        modes,
        shapes_g,
        assemble_s,
        request: *request,
        warnings,
    })
}

/// Where a subcase's modal request comes from: "subcase 1 (METHOD = 10, EIGRL 10)".
fn request_location(subcase: &Subcase) -> String {
    match subcase.method {
        Some(sid) => format!(
            "subcase {} (METHOD = {}, EIGRL {})",
            subcase.id, sid.0, sid.0
        ),
        None => format!("subcase {}", subcase.id),
    }
}

/// A failed modal solve as a diagnostic naming where it arose: the GRID and component of the
/// failing pivot, or the subcase and its EIGRL.
fn modes_diag(model: &Model, dofs: &DofMap, subcase: &Subcase, e: ModesError) -> Diagnostic {
    let at = request_location(subcase);
    match e {
        ModesError::Eigen(EigenError::Factor { sigma, error }) => {
            let d = super::statics::factor_diag(model, dofs, error);
            let mut out = Diagnostic::error(
                "E3102",
                format!(
                    "{at}: K - sigma M cannot be factored at sigma = {sigma:e}: {}",
                    d.message
                ),
            )
            .with_span_opt(d.span);
            out.help = d.help;
            out
        }
        ModesError::Eigen(EigenError::NoMass) => Diagnostic::error(
            "E3103",
            format!(
                "{at}: the model has no mass on its free DOFs (give MAT1 RHO, CONM2 or NSM)"
            ),
        ),
        ModesError::Eigen(EigenError::Negative { count, equation }) => {
            let (what, span) = match equation {
                Some(eq) => {
                    let (w, s) = super::equation_location(model, dofs, eq);
                    (format!(", the first negative pivot at {w}"), s)
                }
                None => (String::new(), None),
            };
            Diagnostic::error(
                "E3104",
                format!(
                    "{at}: K has {count} negative eigenvalue(s) below the lowest shift (unstable structure){what}"
                ),
            )
            .with_span_opt(span)
            .with_help(
                "look for a negative stiffness (CELAS K < 0, GENEL) or a buckled preload near that grid",
            )
        }
        ModesError::Eigen(EigenError::Incomplete {
            shifts,
            count,
            found,
        }) => Diagnostic::error(
            "E3104",
            format!(
                "{at}: Sturm check failed after {shifts} shifts: {count} eigenvalues in the window, {found} found"
            ),
        )
        .with_card("EIGRL")
        .with_help("ask for fewer roots (ND) or a narrower range (V1, V2) on the EIGRL"),
        ModesError::Eigen(EigenError::Unbounded) => Diagnostic::error(
            "E3104",
            format!("{at}: EIGRL gives neither ND nor V2: nothing to compute"),
        )
        .with_card("EIGRL"),
        ModesError::Analyse(error) => Diagnostic::error(
            "E3104",
            format!("{at}: symbolic analysis of K and M failed: {error}"),
        ),
    }
}

/// W3105 naming the grids and components held as massless mechanisms, if any.
fn mechanism_warning(
    model: &Model,
    dofs: &DofMap,
    subcase: &Subcase,
    eqs: &[usize],
) -> Option<Diagnostic> {
    let first = *eqs.first()?;
    let names: Vec<String> = eqs
        .iter()
        .take(10)
        .map(|&e| super::equation_location(model, dofs, e).0)
        .collect();
    let more = if eqs.len() > 10 {
        format!(" and {} more", eqs.len() - 10)
    } else {
        String::new()
    };
    Some(
        Diagnostic::warning(
            "W3105",
            format!(
                "subcase {}: {} massless mechanism(s) (motion with neither stiffness nor mass) held at zero at {}{more}: they are not modes",
                subcase.id,
                eqs.len(),
                names.join(", ")
            ),
        )
        .with_span_opt(super::equation_location(model, dofs, first).1)
        .with_help(
            "a line of CBAR/CBEAM with lumped mass has no torsional inertia, so its rotation about its own axis is massless: PARAM,COUPMASS,1 (consistent mass, torsional inertia) gives it its rigid-body mode",
        ),
    )
}
