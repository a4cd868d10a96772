//! `gearfe run DECK`: read, build, solve, write results.

use super::{CliError, Outcome};
use crate::assembly::Library;
use crate::diag::{Diagnostic, Diagnostics, Severity, SourceMap};
use crate::model::{DofMap, DofState, Model, Sol};
use crate::output::results::{DiagnosticRow, GridRow, ModelSummary, RunResults, SubcaseResults};
use clap::Args;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// Bulk-data deck (NASTRAN-style .bdf/.dat).
    pub deck: PathBuf,
    /// Output folder, replaced as a whole (default: out/run/<deck name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Output formats, comma separated: f06, json, csv, vtk.
    #[arg(long, default_value = "f06,json,csv")]
    pub format: String,
    /// Print less.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Output formats selected.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Formats {
    pub f06: bool,
    pub json: bool,
    pub csv: bool,
    pub vtk: bool,
}

impl Formats {
    pub fn parse(s: &str) -> Result<Self, CliError> {
        let mut f = Formats::default();
        for t in s.split(',').map(str::trim).filter(|t| !t.is_empty()) {
            match t.to_ascii_lowercase().as_str() {
                "f06" => f.f06 = true,
                "json" => f.json = true,
                "csv" => f.csv = true,
                "vtk" => f.vtk = true,
                "all" => {
                    f = Formats {
                        f06: true,
                        json: true,
                        csv: true,
                        vtk: true,
                    }
                }
                other => {
                    return Err(CliError::new(format!(
                    "error: unknown output format `{other}` (expected f06, json, csv, vtk or all)"
                )))
                }
            }
        }
        Ok(f)
    }
}

/// Everything a run produced, for the CLI and for tests.
#[derive(Debug)]
pub struct RunOutput {
    pub results: RunResults,
    pub diagnostics: Diagnostics,
    pub sources: SourceMap,
    /// Normal-modes solutions (SOL 103), for VTK output and callers.
    pub modal: Vec<crate::solvers::modes::ModalSolution>,
    /// The model (kept for mesh outputs).
    pub model: Option<Model>,
}

/// A failed run: rendered diagnostics, plus the raw ones for tests.
#[derive(Debug)]
pub struct RunFailure {
    pub diagnostics: Diagnostics,
    pub sources: SourceMap,
}

impl RunFailure {
    pub fn render(&self) -> String {
        self.diagnostics.render(&self.sources)
    }
}

fn diag_rows(d: &Diagnostics, sources: &SourceMap) -> Vec<DiagnosticRow> {
    d.iter()
        .filter(|d| d.severity != Severity::Note || d.code.starts_with('I'))
        .map(|d| DiagnosticRow {
            severity: d.severity.as_str().to_string(),
            code: d.code.to_string(),
            message: d.message.clone(),
            file: d.span.map(|s| sources.display_path(s.file)),
            line: d.span.map(|s| s.line),
            column: d.span.map(|s| s.col),
        })
        .collect()
}

/// Read and build a model; on any error return every diagnostic.
pub fn load_model(deck: &Path) -> Result<(Model, Diagnostics, SourceMap, f64), RunFailure> {
    let t0 = Instant::now();
    let read = crate::deck::read_deck(deck);
    let mut diags = read.diagnostics;
    if diags.has_errors() {
        diags.sort_by_location();
        return Err(RunFailure {
            diagnostics: diags,
            sources: read.sources,
        });
    }
    let (model, mdiags) = crate::model::build::build_model(&read.deck);
    diags.extend(mdiags);
    if let Some(m) = &model {
        let limits = crate::elements::quality::QualityLimits::default();
        for d in crate::assembly::quality::check_model(m, &limits) {
            diags.push(d);
        }
    }
    let parse_s = t0.elapsed().as_secs_f64();
    match model {
        Some(m) if !diags.has_errors() => Ok((m, diags, read.sources, parse_s)),
        _ => {
            diags.sort_by_location();
            Err(RunFailure {
                diagnostics: diags,
                sources: read.sources,
            })
        }
    }
}

/// Grid rows of a G-set vector for the grids `select` accepts (all components, CD frame).
pub fn grid_rows(
    model: &Model,
    dofs: &DofMap,
    g: &[f64],
    select: impl Fn(usize) -> bool,
) -> Vec<GridRow> {
    let mut rows = Vec::new();
    for (i, n) in model.nodes.iter().enumerate() {
        if !select(i) {
            continue;
        }
        let mut v = [0.0; 6];
        for c in 0..n.ncomp.min(6) {
            if let Some(gi) = dofs.g_index(crate::ids::NodeIdx(i as u32), c) {
                v[c as usize] = g[gi];
            }
        }
        rows.push(GridRow::new(n.id.0, n.cd.0, v));
    }
    rows
}

/// Force and moment resultant (about the basic origin, in basic) of a G-set load-like vector.
pub fn resultant(model: &Model, dofs: &DofMap, g: &[f64]) -> [f64; 6] {
    let mut f = Vector3::zeros();
    let mut m = Vector3::zeros();
    for (i, n) in model.nodes.iter().enumerate() {
        if n.ncomp < 6 {
            continue;
        }
        let node = crate::ids::NodeIdx(i as u32);
        let comp = |c: u8| dofs.g_index(node, c).map_or(0.0, |k| g[k]);
        let mut fl = Vector3::new(comp(0), comp(1), comp(2));
        let mut ml = Vector3::new(comp(3), comp(4), comp(5));
        if let Some(t) = n.frame {
            fl = t * fl;
            ml = t * ml;
        }
        f += fl;
        m += ml + n.x.cross(&fl);
    }
    [f.x, f.y, f.z, m.x, m.y, m.z]
}

/// Sums of |force| and of |moment| + |x cross force| of a G-set vector: the scale against
/// which a resultant is "zero".
pub fn magnitude(model: &Model, dofs: &DofMap, g: &[f64]) -> (f64, f64) {
    let (mut f, mut m) = (0.0, 0.0);
    for (i, n) in model.nodes.iter().enumerate() {
        if n.ncomp < 6 {
            continue;
        }
        let node = crate::ids::NodeIdx(i as u32);
        let comp = |c: u8| dofs.g_index(node, c).map_or(0.0, |k| g[k]);
        let fl = Vector3::new(comp(0), comp(1), comp(2));
        let ml = Vector3::new(comp(3), comp(4), comp(5));
        f += fl.norm();
        m += ml.norm() + n.x.norm() * fl.norm();
    }
    (f, m)
}

fn summary(model: &Model, dofs: &DofMap, nnz: usize) -> ModelSummary {
    ModelSummary {
        grids: model.nodes.len(),
        elements: model.elements.len(),
        g_set: dofs.n_g(),
        f_set: dofs.n_f(),
        spc_components: dofs.count_fixed(crate::model::ConstraintReason::Spc)
            + dofs.count_fixed(crate::model::ConstraintReason::Permanent),
        autospc_components: dofs.count_fixed(crate::model::ConstraintReason::Auto),
        nnz,
    }
}

/// Displacement and SPC-force rows a subcase requests.
fn grid_outputs(
    model: &Model,
    dofs: &DofMap,
    sc: &crate::model::Subcase,
    u_g: &[f64],
    q_g: &[f64],
    out: &mut SubcaseResults,
) {
    if !sc.output.displacement.is_none() {
        out.displacements = grid_rows(model, dofs, u_g, |i| {
            sc.output.displacement.includes(model.nodes[i].id.0)
        });
    }
    if !sc.output.spc_forces.is_none() {
        out.spc_forces = grid_rows(model, dofs, q_g, |i| {
            sc.output.spc_forces.includes(model.nodes[i].id.0)
                && (0..model.nodes[i].ncomp).any(|c| {
                    matches!(
                        dofs.state(crate::ids::NodeIdx(i as u32), c),
                        Some(DofState::Fixed { reason, .. }) if reason != crate::model::ConstraintReason::Auto
                    )
                })
        });
    }
}

/// Applied-load resultant and the reaction balance (forces and moments about the basic
/// origin separately, each relative to the sum of the magnitudes involved: a
/// self-equilibrated patch test has zero resultants; a GENEL whose S is not the rigid-body one
/// balances forces but not moments).
fn balance(
    model: &Model,
    dofs: &DofMap,
    p_g: &[f64],
    q_g: &[f64],
    ground_g: &[f64],
    out: &mut SubcaseResults,
) -> Result<(), Vec<Diagnostic>> {
    use crate::solvers::statics::nan_max;
    out.applied_loads_resultant = resultant(model, dofs, p_g).to_vec();
    let all_reactions: Vec<f64> = q_g.iter().zip(ground_g).map(|(q, g)| q + g).collect();
    let reac = resultant(model, dofs, &all_reactions);
    let p = &out.applied_loads_resultant;
    let (pf, pm) = magnitude(model, dofs, p_g);
    let (qf, qm) = magnitude(model, dofs, &all_reactions);
    // nan_max, not f64::max: a NaN imbalance must fail, not read as "balanced to 0".
    let bal = |r: std::ops::Range<usize>, scale: f64| {
        r.map(|i| (p[i] + reac[i]).abs()).fold(0.0f64, nan_max) / scale.max(f64::MIN_POSITIVE)
    };
    let (fbal, mbal) = (bal(0..3, pf + qf), bal(3..6, pm + qm));
    for (what, v, scale) in [("force", fbal, pf + qf), ("moment", mbal, pm + qm)] {
        if !v.is_finite() {
            return Err(vec![Diagnostic::error(
                "E3023",
                format!(
                    "subcase {}: the {what} balance of loads and reactions is {v} (sum of \
                     magnitudes {scale:e}): loads or reactions overflow double precision",
                    out.id
                ),
            )
            .with_note(format!(
                "applied-load resultant {:?}, reaction resultant {:?}",
                p, reac
            ))]);
        }
    }
    out.extra
        .insert("spc_force_resultant".into(), serde_json::json!(reac));
    out.extra
        .insert("load_balance_relative".into(), serde_json::json!(fbal));
    out.extra
        .insert("moment_balance_relative".into(), serde_json::json!(mbal));
    Ok(())
}

fn autospc_note(sys_auto: usize, grids: usize, spc: Option<crate::ids::SetId>) -> Diagnostic {
    Diagnostic::note(
        "I3001",
        format!(
            "AUTOSPC constrained {sys_auto} component(s) without stiffness at {grids} grid(s) (SPC set {})",
            spc.map_or("none".to_string(), |s| s.0.to_string())
        ),
    )
}

/// SOL 106: gap statics; with `linear` (SOL 101 with CGAP elements) every gap is a linear
/// spring in its initial state, as NASTRAN treats CGAP outside the nonlinear solutions.
fn run_nonlinear(
    model: &Model,
    lib: &Library,
    diags: &mut Diagnostics,
    results: &mut RunResults,
    linear: bool,
) -> Result<(), Vec<Diagnostic>> {
    use crate::output::results::{GapPropertyRow, NonlinearOutput};
    use crate::solvers::nonlinear;
    let opts = nonlinear::Options::default();
    let sol = if linear {
        nonlinear::solve_linear(model, &model.subcases, lib, &opts)?
    } else {
        nonlinear::solve(model, &model.subcases, lib, &opts)?
    };
    if linear {
        diags.push(linear_gap_warning(&sol.gaps));
    }
    for (k, sys) in sol.systems.iter().enumerate() {
        if k == 0 {
            results.model = summary(model, &sys.dofs, sys.nnz);
        }
        if sys.constraints.auto > 0 {
            diags.push(autospc_note(
                sys.constraints.auto,
                sys.constraints.auto_grids,
                sys.spc,
            ));
        }
    }
    let auto: Vec<&nonlinear::GapInfo> = sol.gaps.iter().filter(|g| g.ka_auto).collect();
    if !auto.is_empty() {
        let (lo, hi) = auto.iter().fold((f64::INFINITY, 0.0f64), |(a, b), g| {
            (a.min(g.props.ka), b.max(g.props.ka))
        });
        diags.push(Diagnostic::note(
            "I3110",
            format!(
                "automatic PGAP KA for {} gap(s): {} x the adjacent stiffness along the gap axis, {:.4e} .. {:.4e}",
                auto.len(),
                nonlinear::KA_AUTO_FACTOR,
                lo,
                hi
            ),
        ));
    }
    let props: Vec<GapPropertyRow> = sol
        .gaps
        .iter()
        .map(|g| GapPropertyRow {
            element: g.id,
            ka: g.props.ka,
            kb: g.props.kb,
            kt: g.props.kt,
            mu1: g.props.mu1,
            mu2: g.props.mu2,
            u0: g.props.u0,
            f0: g.props.f0,
            ka_automatic: g.ka_auto,
            adjacent_stiffness: g.adjacent_stiffness,
        })
        .collect();
    for (ri, r) in sol.results.iter().enumerate() {
        let Some(sc) = model.subcases.iter().find(|s| s.id == r.subcase) else {
            continue;
        };
        let dofs = &sol.systems[r.system].dofs;
        let mut out = SubcaseResults {
            id: sc.id,
            label: sc.label.clone(),
            ..Default::default()
        };
        grid_outputs(model, dofs, sc, &r.u_g, &r.q_g, &mut out);
        balance(model, dofs, &r.p_g, &r.q_g, &r.ground_g, &mut out)?;
        out.residual = Some(r.residual);
        crate::cli::recover::element_results(model, dofs, lib, sc, &r.u_g, &mut out)?;
        for g in &r.gaps {
            if sc.output.element_forces.includes(g.element) {
                let code = match g.status {
                    "open" => 0.0,
                    "slip" => 2.0,
                    _ => 1.0,
                };
                out.element_forces.push(crate::output::results::ElementRow {
                    element: g.element,
                    card: "CGAP".into(),
                    values: std::collections::BTreeMap::from([
                        ("axial_force".to_string(), g.axial_force),
                        ("lateral_force_y".to_string(), g.lateral_force_y),
                        ("lateral_force_z".to_string(), g.lateral_force_z),
                        ("rel_u".to_string(), g.rel_u),
                        ("rel_v".to_string(), g.rel_v),
                        ("rel_w".to_string(), g.rel_w),
                        ("slip_y".to_string(), g.slip_y),
                        ("slip_z".to_string(), g.slip_z),
                        ("status_code".to_string(), code),
                    ]),
                });
            }
        }
        let p = match sc.nlparm.and_then(|id| model.nonlinear.get(&id)) {
            _ if linear => crate::model::NonlinearParams {
                ninc: 1,
                ..opts.default_params
            },
            Some(p) => *p,
            None => opts.default_params,
        };
        let conv: String = [(p.conv_u, 'U'), (p.conv_p, 'P'), (p.conv_w, 'W')]
            .iter()
            .filter(|(on, _)| *on)
            .map(|(_, c)| *c)
            .collect();
        out.nonlinear = Some(NonlinearOutput {
            nlparm: p.id.0,
            ninc: p.ninc,
            max_iter: p.max_iter,
            conv,
            eps_u: p.eps_u,
            eps_p: p.eps_p,
            eps_w: p.eps_w,
            intout: p.intout,
            increments: r.increments.clone(),
            gaps: r.gaps.clone(),
            gap_properties: if ri == 0 { props.clone() } else { Vec::new() },
        });
        crate::cli::recover::check_finite(model, &out)?;
        results.subcases.push(out);
    }
    results
        .timing_s
        .insert("assemble".into(), sol.timing.assemble);
    results.timing_s.insert("factor".into(), sol.timing.factor);
    results.timing_s.insert("solve".into(), sol.timing.solve);
    Ok(())
}

/// W3112: CGAP in a linear solution, with the gaps whose F0 or negative U0 (interference)
/// have no effect there.
fn linear_gap_warning(gaps: &[crate::solvers::nonlinear::GapInfo]) -> Diagnostic {
    let open = gaps.iter().filter(|g| g.props.u0 > 0.0).count();
    let list = |f: &dyn Fn(&crate::solvers::nonlinear::GapInfo) -> bool| -> Vec<String> {
        gaps.iter()
            .filter(|g| f(g))
            .map(|g| g.id.to_string())
            .collect()
    };
    let f0 = list(&|g| g.props.f0 != 0.0);
    let interference = list(&|g| g.props.u0 < 0.0);
    let mut msg = format!(
        "SOL 101 treats the {} CGAP element(s) as linear springs in their initial state, as \
         NASTRAN: {} open (U0 > 0: axial KB, no lateral stiffness) and {} closed (U0 <= 0: \
         axial KA, lateral KT); no gap opens, closes or slips",
        gaps.len(),
        open,
        gaps.len() - open
    );
    let short = |v: &[String]| {
        if v.len() > 10 {
            format!("{} and {} more", v[..10].join(", "), v.len() - 10)
        } else {
            v.join(", ")
        }
    };
    if !f0.is_empty() {
        msg.push_str(&format!(
            "; PGAP F0 (preload) is not applied for CGAP {}",
            short(&f0)
        ));
    }
    if !interference.is_empty() {
        msg.push_str(&format!(
            "; the interference force KA |U0| of negative U0 is not applied for CGAP {}",
            short(&interference)
        ));
    }
    Diagnostic::warning("W3112", msg)
        .with_card("CGAP")
        .with_help("use SOL 106 (with NLPARM) for contact that opens, closes or slips")
}

/// Run a deck and return results (no files written).
pub fn run_deck(deck: &Path) -> Result<RunOutput, RunFailure> {
    let (model, mut diags, sources, parse_s) = load_model(deck)?;
    let lib = Library::for_model(&model);
    let sol = model.sol.unwrap_or(Sol::Statics);
    let mut modal = Vec::new();
    let mut results = RunResults::new(
        deck.display().to_string(),
        model.title.clone(),
        sol.number(),
    );
    results.timing_s.insert("parse".into(), parse_s);
    let fail = |d: Vec<Diagnostic>, diags: &mut Diagnostics, sources: &SourceMap| {
        for x in d {
            diags.push(x);
        }
        RunFailure {
            diagnostics: diags.clone(),
            sources: sources.clone(),
        }
    };
    match sol {
        Sol::Statics
            if model
                .elements
                .iter()
                .any(|e| matches!(e.kind, crate::model::ElementKind::Gap { .. })) =>
        {
            run_nonlinear(&model, &lib, &mut diags, &mut results, true)
                .map_err(|d| fail(d, &mut diags, &sources))?
        }
        Sol::Statics => {
            let sol = crate::solvers::statics::solve(&model, &model.subcases, &lib)
                .map_err(|d| fail(d, &mut diags, &sources))?;
            for w in &sol.warnings {
                diags.push(w.clone());
            }
            for (k, sys) in sol.systems.iter().enumerate() {
                if k == 0 {
                    results.model = summary(&model, &sys.dofs, sys.nnz);
                }
                if sys.constraints.auto > 0 {
                    diags.push(autospc_note(
                        sys.constraints.auto,
                        sys.constraints.auto_grids,
                        sys.spc,
                    ));
                }
            }
            for r in &sol.results {
                let sc = model
                    .subcases
                    .iter()
                    .find(|s| s.id == r.subcase)
                    .cloned()
                    .unwrap_or_else(|| model.subcases[0].clone());
                let dofs = &sol.systems[r.system].dofs;
                let mut out = SubcaseResults {
                    id: sc.id,
                    label: sc.label.clone(),
                    ..Default::default()
                };
                grid_outputs(&model, dofs, &sc, &r.u_g, &r.q_g, &mut out);
                balance(&model, dofs, &r.p_g, &r.q_g, &r.ground_g, &mut out)
                    .map_err(|d| fail(d, &mut diags, &sources))?;
                out.residual = Some(r.residual);
                crate::cli::recover::element_results(&model, dofs, &lib, &sc, &r.u_g, &mut out)
                    .map_err(|d| fail(d, &mut diags, &sources))?;
                crate::cli::recover::check_finite(&model, &out)
                    .map_err(|d| fail(d, &mut diags, &sources))?;
                results.subcases.push(out);
            }
            results
                .timing_s
                .insert("assemble".into(), sol.timing.assemble);
            results.timing_s.insert("factor".into(), sol.timing.factor);
            results.timing_s.insert("solve".into(), sol.timing.solve);
        }
        Sol::Modes => {
            let mut assemble = 0.0;
            let mut t = crate::solvers::modes::ModeTiming::default();
            for sc in &model.subcases {
                let ms = crate::solvers::modes::solve_model(&model, sc, &lib)
                    .map_err(|d| fail(d, &mut diags, &sources))?;
                if modal.is_empty() {
                    results.model = summary(&model, &ms.dofs, ms.nnz);
                }
                if ms.constraints.auto > 0 {
                    diags.push(Diagnostic::note(
                        "I3001",
                        format!(
                            "AUTOSPC constrained {} component(s) without stiffness at {} grid(s) (SPC set {})",
                            ms.constraints.auto,
                            ms.constraints.auto_grids,
                            sc.spc.map_or("none".to_string(), |s| s.0.to_string())
                        ),
                    ));
                }
                ms.warnings.iter().for_each(|w| diags.push(w.clone()));
                assemble += ms.assemble_s;
                t.analyse += ms.modes.timing.analyse;
                t.factor += ms.modes.timing.factor;
                t.iterate += ms.modes.timing.iterate;
                t.post += ms.modes.timing.post;
                let out = modal_results(&model, sc, &ms);
                crate::cli::recover::check_finite(&model, &out)
                    .map_err(|d| fail(d, &mut diags, &sources))?;
                results.subcases.push(out);
                modal.push(ms);
            }
            results.timing_s.insert("assemble".into(), assemble);
            results.timing_s.insert("analyse".into(), t.analyse);
            results.timing_s.insert("factor".into(), t.factor);
            results.timing_s.insert("solve".into(), t.iterate + t.post);
        }
        Sol::Nonlinear => run_nonlinear(&model, &lib, &mut diags, &mut results, false)
            .map_err(|d| fail(d, &mut diags, &sources))?,
    }
    results.diagnostics = diag_rows(&diags, &sources);
    // Backstop: whatever escaped the checks above (summary statistics, solver-specific
    // extras) is refused here rather than written as null/NaN.
    let bad = crate::output::finite::non_finite_paths(&results, 5);
    if !bad.is_empty() {
        let d = Diagnostic::error(
            "E3025",
            format!(
                "the results hold non-finite numbers (NaN or inf) at {}",
                bad.join(", ")
            ),
        )
        .with_help("the inputs overflow double precision somewhere: check the magnitudes of the real fields");
        return Err(fail(vec![d], &mut diags, &sources));
    }
    Ok(RunOutput {
        results,
        diagnostics: diags,
        sources,
        modal,
        model: Some(model),
    })
}

/// Eigenvalue table, Sturm check and (selected) shapes of one modal subcase.
pub fn modal_results(
    model: &Model,
    sc: &crate::model::Subcase,
    ms: &crate::solvers::modes::ModalSolution,
) -> SubcaseResults {
    use crate::output::results::{ModeRow, ModeShape, SturmRow};
    let m = &ms.modes;
    let mut out = SubcaseResults {
        id: sc.id,
        label: sc.label.clone(),
        ..Default::default()
    };
    out.modes = (0..m.len())
        .map(|i| ModeRow {
            mode: i + 1,
            eigenvalue: m.eigenvalues[i],
            radians: m.radians(i),
            frequency_hz: m.frequency_hz(i),
            generalized_mass: m.generalized_mass[i],
            generalized_stiffness: m.generalized_stiffness[i],
            residual: m.residuals[i],
        })
        .collect();
    out.sturm = Some(SturmRow {
        shift: m.sturm.upper,
        count_below_upper: m.sturm.count,
        found: m.sturm.found,
    });
    if !sc.output.displacement.is_none() {
        out.eigenvectors = ms
            .shapes_g
            .iter()
            .enumerate()
            .map(|(i, g)| ModeShape {
                mode: i + 1,
                frequency_hz: m.frequency_hz(i),
                grids: grid_rows(model, &ms.dofs, g, |k| {
                    sc.output.displacement.includes(model.nodes[k].id.0)
                }),
            })
            .collect();
    }
    out.residual = m.residuals.iter().copied().reduce(f64::max);
    let ex = &mut out.extra;
    // Absent (not null) without a lower bound: null is what a non-finite number becomes.
    if let Some(lower) = m.sturm.lower {
        ex.insert("sturm_lower_bound".into(), serde_json::json!(lower));
    }
    ex.insert(
        "rigid_body_modes".into(),
        serde_json::json!(m.rigid_body_count()),
    );
    ex.insert("shifts".into(), serde_json::json!(m.shifts));
    ex.insert("eigen_stats".into(), serde_json::json!(m.stats));
    ex.insert("nnz_l".into(), serde_json::json!(m.nnz_l));
    ex.insert(
        "normalization".into(),
        serde_json::json!(match ms.request.norm {
            crate::solvers::modes::Norm::Mass => "MASS",
            crate::solvers::modes::Norm::Max => "MAX",
        }),
    );
    out
}

/// Write the selected formats into `dir`; returns the paths written (relative to `dir`).
pub fn write_outputs(
    out: &mut RunOutput,
    dir: &Path,
    stem: &str,
    formats: Formats,
) -> Result<(), CliError> {
    let mut written = Vec::new();
    if formats.csv {
        for sc in &out.results.subcases {
            if !sc.displacements.is_empty() {
                let name = format!("{stem}_sc{}_displacements.csv", sc.id);
                crate::fsio::write_file(
                    &dir.join(&name),
                    crate::output::csv::grid_rows(sc.id, &sc.displacements).as_bytes(),
                )?;
                written.push(name);
            }
            if !sc.spc_forces.is_empty() {
                let name = format!("{stem}_sc{}_spc_forces.csv", sc.id);
                crate::fsio::write_file(
                    &dir.join(&name),
                    crate::output::csv::grid_rows(sc.id, &sc.spc_forces).as_bytes(),
                )?;
                written.push(name);
            }
            for (what, rows) in [("forces", &sc.element_forces), ("stresses", &sc.stresses)] {
                let mut cards: Vec<&str> = rows.iter().map(|r| r.card.as_str()).collect();
                cards.sort();
                cards.dedup();
                for card in cards {
                    let group: Vec<_> = rows.iter().filter(|r| r.card == card).collect();
                    let name = format!("{stem}_sc{}_{}_{what}.csv", sc.id, card.to_lowercase());
                    crate::fsio::write_file(
                        &dir.join(&name),
                        crate::output::csv::element_rows(sc.id, &group).as_bytes(),
                    )?;
                    written.push(name);
                }
            }
        }
    }
    if formats.csv {
        let mut shape_files: Vec<(u32, String)> = Vec::new();
        for sc in &out.results.subcases {
            if sc.modes.is_empty() {
                continue;
            }
            let name = format!("{stem}_sc{}_eigenvalues.csv", sc.id);
            let mut t = String::from(
                "subcase,mode,eigenvalue_rad2_per_s2,radians_rad_per_s,cycles_hz,generalized_mass,generalized_stiffness,residual\n",
            );
            for m in &sc.modes {
                t.push_str(&format!(
                    "{},{},{:e},{:e},{:e},{:e},{:e},{:e}\n",
                    sc.id,
                    m.mode,
                    m.eigenvalue,
                    m.radians,
                    m.frequency_hz,
                    m.generalized_mass,
                    m.generalized_stiffness,
                    m.residual
                ));
            }
            crate::fsio::write_file(&dir.join(&name), t.as_bytes())?;
            written.push(name);
            if !sc.eigenvectors.is_empty() {
                let name = format!("{stem}_sc{}_mode_shapes.csv", sc.id);
                let mut t = String::from("subcase,mode,frequency_hz,grid,cd,t1,t2,t3,r1,r2,r3\n");
                for ms in &sc.eigenvectors {
                    for g in &ms.grids {
                        let v = g.values();
                        t.push_str(&format!(
                            "{},{},{:e},{},{},{:e},{:e},{:e},{:e},{:e},{:e}\n",
                            sc.id,
                            ms.mode,
                            ms.frequency_hz,
                            g.grid,
                            g.cd,
                            v[0],
                            v[1],
                            v[2],
                            v[3],
                            v[4],
                            v[5]
                        ));
                    }
                }
                crate::fsio::write_file(&dir.join(&name), t.as_bytes())?;
                written.push(name.clone());
                shape_files.push((sc.id, name));
            }
        }
        for (id, name) in shape_files {
            if let Some(sc) = out.results.subcases.iter_mut().find(|s| s.id == id) {
                sc.mode_shapes.push(name);
            }
        }
    }
    if formats.vtk {
        if let Some(model) = &out.model {
            for ms in &out.modal {
                let vecs: Vec<Vec<[f64; 3]>> = ms
                    .shapes_g
                    .iter()
                    .map(|g| crate::output::vtk::basic_translations(model, &ms.dofs, g))
                    .collect();
                let fields: Vec<crate::output::vtk::PointVectors> = vecs
                    .iter()
                    .enumerate()
                    .map(|(i, v)| crate::output::vtk::PointVectors {
                        name: format!("mode_{}_{:.6e}Hz", i + 1, ms.modes.frequency_hz(i)),
                        values: v,
                    })
                    .collect();
                let name = format!("{stem}_sc{}_modes.vtk", ms.subcase);
                let text = crate::output::vtk::render(model, &out.results.title, &fields);
                crate::fsio::write_file(&dir.join(&name), text.as_bytes())?;
                written.push(name.clone());
                if let Some(sc) = out.results.subcases.iter_mut().find(|s| s.id == ms.subcase) {
                    sc.mode_shapes.push(name);
                }
            }
        }
    }
    if formats.f06 {
        let name = format!("{stem}.f06");
        written.push(name.clone());
        out.results.outputs = written.clone();
        crate::fsio::write_file(
            &dir.join(&name),
            crate::output::f06::render(&out.results).as_bytes(),
        )?;
    }
    if formats.json {
        let name = format!("{stem}.json");
        written.push(name.clone());
        out.results.outputs = written.clone();
        let text = serde_json::to_string_pretty(&out.results)
            .map_err(|e| CliError::new(format!("error: cannot serialise results: {e}")))?;
        crate::fsio::write_file(&dir.join(&name), text.as_bytes())?;
    }
    out.results.outputs = written;
    Ok(())
}

pub fn run(args: &RunArgs) -> Result<Outcome, CliError> {
    let formats = Formats::parse(&args.format)?;
    let stem = args
        .deck
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "deck".into());
    let set = crate::fsio::OutputSet::for_command(args.out.as_deref(), "run", &args.deck)?;
    let dir = set.final_dir().to_path_buf();
    let mut out = run_deck(&args.deck).map_err(|f| CliError::new(f.render()))?;
    let warn = out.diagnostics.render(&out.sources);
    if !warn.is_empty() && !args.quiet {
        eprint!("{warn}");
    }
    write_outputs(&mut out, set.dir(), &stem, formats)?;
    set.commit()?;
    if !args.quiet {
        print!("{}", super::report::summary(&out.results, &dir));
    }
    Ok(Outcome::Success)
}
