//! Element result recovery for output requests (FORCE, STRESS) after a solve.

use crate::assembly::Library;
use crate::diag::Diagnostic;
use crate::model::{DofMap, Model, Subcase};
use crate::output::results::SubcaseResults;

/// Fill element forces and stresses of `out` for the requested elements.
pub fn element_results(
    model: &Model,
    dofs: &DofMap,
    lib: &Library,
    sc: &Subcase,
    u_g: &[f64],
    out: &mut SubcaseResults,
) -> Result<(), Vec<Diagnostic>> {
    if sc.output.element_forces.is_none() && sc.output.stresses.is_none() {
        return Ok(());
    }
    for e in &model.elements {
        let want_f = sc.output.element_forces.includes(e.id.0);
        let want_s = sc.output.stresses.includes(e.id.0);
        if !(want_f || want_s) {
            continue;
        }
        let (forces, stresses) = lib.recover(model, dofs, e, u_g).map_err(|err| {
            vec![
                Diagnostic::error("E2402", format!("{} {}: {err}", e.card, e.id))
                    .with_span_opt(e.span),
            ]
        })?;
        if want_f {
            out.element_forces.extend(forces);
        }
        if want_s {
            out.stresses.extend(stresses);
        }
    }
    Ok(())
}

/// Every number of one subcase's results checked finite: displacements and SPC forces by grid
/// and component, element forces and stresses by element and quantity, eigenvalue-table
/// entries and mode shapes by mode, the residual and the load resultant. A non-finite value
/// is an error (E3023 recovered quantities, E3024 modal results) naming where it arose; a run
/// never returns NaN or inf as an answer.
pub fn check_finite(model: &Model, out: &SubcaseResults) -> Result<(), Vec<Diagnostic>> {
    const COMP: [&str; 6] = ["T1", "T2", "T3", "R1", "R2", "R3"];
    let sc = out.id;
    let grid_span = |g: u32| {
        model
            .node_of
            .get(&crate::ids::GridId(g))
            .and_then(|&n| model.node(n).span)
    };
    let grids = |what: &str, rows: &[crate::output::results::GridRow]| {
        rows.iter().find_map(|r| {
            let v = r.values();
            let c = v.iter().position(|x| !x.is_finite())?;
            Some(
                Diagnostic::error(
                    "E3023",
                    format!(
                        "subcase {sc}: {what} of GRID {} component {} ({}) is {}",
                        r.grid,
                        c + 1,
                        COMP[c],
                        v[c]
                    ),
                )
                .with_span_opt(grid_span(r.grid)),
            )
        })
    };
    let elements = |what: &str, rows: &[crate::output::results::ElementRow]| {
        rows.iter().find_map(|r| {
            let (k, v) = r.values.iter().find(|(_, v)| !v.is_finite())?;
            let span = model
                .elements
                .iter()
                .find(|e| e.id.0 == r.element)
                .and_then(|e| e.span);
            Some(
                Diagnostic::error(
                    "E3023",
                    format!(
                        "subcase {sc}: {what} `{k}` of {} {} is {v}",
                        r.card, r.element
                    ),
                )
                .with_span_opt(span)
                .with_card(r.card.clone()),
            )
        })
    };
    let mut errs: Vec<Diagnostic> = [
        grids("the displacement", &out.displacements),
        grids("the SPC force", &out.spc_forces),
        elements("the element force", &out.element_forces),
        elements("the stress", &out.stresses),
    ]
    .into_iter()
    .flatten()
    .collect();
    for m in &out.modes {
        let vals = [
            ("eigenvalue", m.eigenvalue),
            ("circular frequency", m.radians),
            ("frequency", m.frequency_hz),
            ("generalized mass", m.generalized_mass),
            ("generalized stiffness", m.generalized_stiffness),
            ("residual", m.residual),
        ];
        if let Some((what, v)) = vals.iter().find(|(_, v)| !v.is_finite()) {
            errs.push(Diagnostic::error(
                "E3024",
                format!("subcase {sc}: the {what} of mode {} is {v}", m.mode),
            ));
            break;
        }
    }
    for s in &out.eigenvectors {
        if let Some(d) = grids(&format!("mode {} shape", s.mode), &s.grids) {
            errs.push(Diagnostic { code: "E3024", ..d });
            break;
        }
    }
    if let Some(v) = out.applied_loads_resultant.iter().find(|v| !v.is_finite()) {
        errs.push(Diagnostic::error(
            "E3023",
            format!("subcase {sc}: the applied-load resultant has a component {v}"),
        ));
    }
    if let Some(r) = out.residual.filter(|r| !r.is_finite()) {
        errs.push(Diagnostic::error(
            "E3023",
            format!("subcase {sc}: the equilibrium residual is {r}"),
        ));
    }
    if errs.is_empty() {
        Ok(())
    } else {
        Err(errs)
    }
}
