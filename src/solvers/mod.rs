//! Global solvers: sparse Cholesky with nested-dissection ordering, statics, Lanczos normal
//! modes with a Sturm check, nonlinear gap statics.

pub mod contact2d;
pub mod factor;
pub mod lanczos;
pub mod modes;
pub mod nonlinear;
pub mod ordering;
pub mod statics;

use crate::assembly::ElementFailure;
use crate::diag::Diagnostic;
use crate::model::{DofMap, Model};

/// "GRID g component c" of a free-set equation, with the grid's span: where every solver
/// diagnostic about an equation (singular pivot, negative pivot, stiffness spread, massless
/// mechanism) points.
pub fn equation_location(
    model: &Model,
    dofs: &DofMap,
    eq: usize,
) -> (String, Option<crate::diag::Span>) {
    match dofs.node_of_eq(eq) {
        Some((n, c)) => (
            format!("GRID {} component {}", model.node(n).id, c + 1),
            model.node(n).span,
        ),
        None => (format!("free equation {eq}"), None),
    }
}

/// Diagnostics for failing elements (one per element, with its id and card).
pub fn element_failures(model: &Model, fails: Vec<ElementFailure>) -> Vec<Diagnostic> {
    fails
        .into_iter()
        .map(|f| {
            let e = &model.elements[f.element];
            Diagnostic::error("E2401", format!("{} {}: {}", e.card, e.id, f.error))
                .with_span_opt(e.span)
                .with_card(e.card)
        })
        .collect()
}
