//! Element geometry quality checks over a whole model, before any assembly: shell and plane
//! elements are measured by `elements::quality` (aspect, skew, taper, warp, interior angles,
//! Jacobian sign) and every exceeded limit is reported as one warning per element naming the
//! element id; an inverted element is an error. Solids are checked where their stiffness is
//! computed (a negative Jacobian there stops the run with E2401 naming the element).

use crate::diag::Diagnostic;
use crate::elements::quality::{check_plane, check_shell, QualityLimits};
use crate::model::{ElementKind, Model};

/// Warnings (W2401) and errors (E2404) for the shell and plane elements of `model`.
pub fn check_model(model: &Model, limits: &QualityLimits) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for e in &model.elements {
        let report = match &e.kind {
            ElementKind::Shell { nodes, .. } => {
                let x: Vec<[f64; 3]> = nodes
                    .iter()
                    .map(|n| {
                        let p = model.node(*n).x;
                        [p.x, p.y, p.z]
                    })
                    .collect();
                check_shell(&x, limits)
            }
            ElementKind::Plane { nodes, .. } => {
                // Plane elements live in the basic X-Y plane (as the kernels assume).
                let x: Vec<[f64; 2]> = nodes
                    .iter()
                    .map(|n| {
                        let p = model.node(*n).x;
                        [p.x, p.y]
                    })
                    .collect();
                check_plane(&x, limits)
            }
            _ => continue,
        };
        match report {
            Ok(r) if r.warnings.is_empty() => {}
            Ok(r) => {
                let list: Vec<String> = r.warnings.iter().map(|w| w.to_string()).collect();
                out.push(
                    Diagnostic::warning(
                        "W2401",
                        format!("{} {}: poor shape: {}", e.card, e.id, list.join("; ")),
                    )
                    .with_span_opt(e.span)
                    .with_card(e.card)
                    .with_help(
                        "results near this element may be inaccurate; refine or reshape the mesh",
                    ),
                );
            }
            Err(err) => out.push(
                Diagnostic::error("E2404", format!("{} {}: {}", e.card, e.id, err))
                    .with_span_opt(e.span)
                    .with_card(e.card)
                    .with_help(
                        "check the grid order (connectivity) and coordinates of this element",
                    ),
            ),
        }
    }
    out
}
