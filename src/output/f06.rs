//! The f06-like text report: NASTRAN's table layout (spaced headings, POINT ID. / TYPE
//! columns, E-format with two-digit exponents) so an analyst finds results where they expect.

use super::results::{ElementRow, GridRow, RunResults, SubcaseResults};
use std::fmt::Write as _;

/// NASTRAN-style real: 1.234567E-03, sign column kept, 0.0 printed as `0.0`.
pub fn e13(v: f64) -> String {
    if v == 0.0 {
        return "0.0".to_string();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let s = format!("{:.6E}", v);
    match s.split_once('E') {
        Some((m, e)) => {
            let exp: i32 = e.parse().unwrap_or(0);
            format!("{m}E{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
        }
        None => s,
    }
}

fn spaced(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c == ' ' {
                "  ".to_string()
            } else {
                format!("{c} ")
            }
        })
        .collect::<String>()
        .trim_end()
        .to_string()
}

fn heading(out: &mut String, r: &RunResults, sc: &SubcaseResults, title: &str) {
    let _ = writeln!(out, "1    {:<60}{:>30}", r.title, r.engine);
    let _ = writeln!(out, "0    SUBCASE {:<8}{}", sc.id, sc.label);
    let _ = writeln!(out, "{:^110}", spaced(title));
    let _ = writeln!(out, " ");
}

fn grid_table(out: &mut String, rows: &[GridRow]) {
    let _ = writeln!(
        out,
        "      POINT ID.   TYPE          T1             T2             T3             R1             R2             R3"
    );
    for g in rows {
        let v = g.values();
        let _ = write!(out, "{:>14}      G   ", g.grid);
        for x in v {
            let _ = write!(out, " {:>14}", e13(x));
        }
        let _ = writeln!(out);
    }
    let _ = writeln!(out);
}

fn element_table(out: &mut String, rows: &[ElementRow]) {
    // Group by card so each table has one set of columns.
    let mut cards: Vec<&str> = rows.iter().map(|r| r.card.as_str()).collect();
    cards.dedup();
    cards.sort();
    cards.dedup();
    for card in cards {
        let group: Vec<&ElementRow> = rows.iter().filter(|r| r.card == card).collect();
        let keys: Vec<&String> = group[0].values.keys().collect();
        let _ = writeln!(out, "     ELEMENT TYPE {card}");
        let _ = write!(out, "      ELEMENT ID.");
        for k in &keys {
            let _ = write!(out, " {:>14}", k.to_uppercase());
        }
        let _ = writeln!(out);
        for r in group {
            let _ = write!(out, "{:>16}", r.element);
            for k in &keys {
                let _ = write!(
                    out,
                    " {:>14}",
                    e13(r.values.get(*k).copied().unwrap_or(0.0))
                );
            }
            let _ = writeln!(out);
        }
        let _ = writeln!(out);
    }
}

fn gap_table(out: &mut String, rows: &[crate::solvers::nonlinear::GapRow]) {
    let _ = writeln!(
        out,
        "    ELEMENT      AXIAL-FORCE    SHEAR-FORCE-Y  SHEAR-FORCE-Z      AXIAL-U        TOTAL-V        TOTAL-W        SLIP-V         SLIP-W     STATUS"
    );
    for g in rows {
        let _ = writeln!(
            out,
            "{:>11}   {:>14} {:>14} {:>14} {:>14} {:>14} {:>14} {:>14} {:>14}   {}",
            g.element,
            e13(g.axial_force),
            e13(g.lateral_force_y),
            e13(g.lateral_force_z),
            e13(g.rel_u),
            e13(g.rel_v),
            e13(g.rel_w),
            e13(g.slip_y),
            e13(g.slip_z),
            g.status.to_uppercase()
        );
    }
    let _ = writeln!(out);
}

/// SOL 106: per-increment convergence table and gap tables (every increment with INTOUT,
/// else the end of the subcase).
fn nonlinear_tables(
    out: &mut String,
    r: &RunResults,
    sc: &SubcaseResults,
    nl: &super::results::NonlinearOutput,
) {
    heading(out, r, sc, "NONLINEAR ITERATIONS");
    let _ = writeln!(
        out,
        "     NLPARM {}  NINC {}  MAXITER {}  CONV {}  EPSU {}  EPSP {}  EPSW {}",
        nl.nlparm,
        nl.ninc,
        nl.max_iter,
        nl.conv,
        e13(nl.eps_u),
        e13(nl.eps_p),
        e13(nl.eps_w)
    );
    let _ = writeln!(
        out,
        "     INCR   LOAD FACTOR   ITER   BISECT      EPSU           EPSP           EPSW       CHANGES  FACTORS   OPEN  CLOSED  SLIP"
    );
    for i in &nl.increments {
        let x = &i.report;
        let _ = writeln!(
            out,
            "{:>9}   {:>11.6} {:>6} {:>8}  {:>14} {:>14} {:>14} {:>8} {:>8} {:>6} {:>7} {:>5}",
            x.increment,
            x.load_factor,
            x.iterations,
            x.bisections,
            e13(x.eps_u),
            e13(x.eps_p),
            e13(x.eps_w),
            x.state_changes,
            x.factorizations,
            x.open,
            x.closed,
            x.slipping
        );
    }
    let _ = writeln!(out);
    if nl.gaps.is_empty() {
        return;
    }
    if nl.intout {
        for i in &nl.increments {
            heading(
                out,
                r,
                sc,
                &format!(
                    "GAP ELEMENTS (CGAP) INCREMENT {} LOAD FACTOR {:.4}",
                    i.report.increment, i.report.load_factor
                ),
            );
            gap_table(out, &i.gaps);
        }
    } else {
        heading(out, r, sc, "GAP ELEMENTS (CGAP)");
        gap_table(out, &nl.gaps);
    }
}

/// Render the whole report.
pub fn render(r: &RunResults) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "1    {:<60}{:>30}", r.title, r.engine);
    let _ = writeln!(out, "0    DECK {}", r.deck);
    let _ = writeln!(out, "0    SOL {}", r.solution);
    let m = &r.model;
    let _ = writeln!(
        out,
        "0    MODEL SUMMARY: {} GRIDS, {} ELEMENTS, G-SET {}, F-SET {}, SPC {}, AUTOSPC {}, NONZEROS {}",
        m.grids, m.elements, m.g_set, m.f_set, m.spc_components, m.autospc_components, m.nnz
    );
    for d in &r.diagnostics {
        let loc = match (&d.file, d.line) {
            (Some(f), Some(l)) => format!("{f}:{l}: "),
            _ => String::new(),
        };
        let _ = writeln!(
            out,
            " *** {} {} {loc}{}",
            d.severity.to_uppercase(),
            d.code,
            d.message
        );
    }
    let _ = writeln!(out);
    for sc in &r.subcases {
        if !sc.applied_loads_resultant.is_empty() {
            heading(&mut out, r, sc, "OLOAD    RESULTANT");
            let v = &sc.applied_loads_resultant;
            let _ = writeln!(
                out,
                "  T1 {}  T2 {}  T3 {}  R1 {}  R2 {}  R3 {}   (about the basic origin)",
                e13(v[0]),
                e13(v[1]),
                e13(v[2]),
                e13(v[3]),
                e13(v[4]),
                e13(v[5])
            );
            let _ = writeln!(out);
        }
        if !sc.modes.is_empty() {
            heading(&mut out, r, sc, "REAL EIGENVALUES");
            let _ = writeln!(out, "   MODE    EXTRACTION      EIGENVALUE            RADIANS             CYCLES            GENERALIZED         GENERALIZED       RESIDUAL");
            let _ = writeln!(out, "    NO.       ORDER                                                                       MASS              STIFFNESS");
            for md in &sc.modes {
                let _ =
                    writeln!(
                    out,
                    "{:>8}{:>10}       {:>14}     {:>14}     {:>14}     {:>14}     {:>14}  {:>12}",
                    md.mode, md.mode, e13(md.eigenvalue), e13(md.radians), e13(md.frequency_hz),
                    e13(md.generalized_mass), e13(md.generalized_stiffness), e13(md.residual)
                );
            }
            if let Some(s) = &sc.sturm {
                let _ = writeln!(
                    out,
                    "\n     STURM SEQUENCE CHECK: {} EIGENVALUES BELOW THE UPPER BOUND (SHIFT {}), {} FOUND{}",
                    s.count_below_upper,
                    e13(s.shift),
                    s.found,
                    if s.count_below_upper == s.found { " - NONE MISSED" } else { " - *** MODES MISSED ***" }
                );
            }
            let _ = writeln!(out);
        }
        for ev in &sc.eigenvectors {
            heading(
                &mut out,
                r,
                sc,
                &format!("REAL EIGENVECTOR NO. {}", ev.mode),
            );
            let _ = writeln!(
                out,
                "      EIGENVALUE = {}    CYCLES = {}",
                e13(sc.modes.get(ev.mode.wrapping_sub(1)).map_or(
                    (2.0 * std::f64::consts::PI * ev.frequency_hz).powi(2),
                    |m| m.eigenvalue
                )),
                e13(ev.frequency_hz)
            );
            grid_table(&mut out, &ev.grids);
        }
        if !sc.displacements.is_empty() {
            heading(&mut out, r, sc, "DISPLACEMENT VECTOR");
            grid_table(&mut out, &sc.displacements);
        }
        if !sc.spc_forces.is_empty() {
            heading(&mut out, r, sc, "FORCES OF SINGLE-POINT CONSTRAINT");
            grid_table(&mut out, &sc.spc_forces);
        }
        if !sc.element_forces.is_empty() {
            heading(&mut out, r, sc, "FORCES IN ELEMENTS");
            element_table(&mut out, &sc.element_forces);
        }
        if !sc.stresses.is_empty() {
            heading(&mut out, r, sc, "STRESSES IN ELEMENTS");
            element_table(&mut out, &sc.stresses);
        }
        if let Some(nl) = &sc.nonlinear {
            nonlinear_tables(&mut out, r, sc, nl);
        }
        if let Some(res) = sc.residual {
            let _ = writeln!(
                out,
                "     EPSILON (RELATIVE EQUILIBRIUM RESIDUAL) = {}\n",
                e13(res)
            );
        }
    }
    let _ = writeln!(
        out,
        "                                        * * * END OF JOB * * *"
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nastran_real_format() {
        assert_eq!(e13(7.936508e-3), "7.936508E-03");
        assert_eq!(e13(-1.5e12), "-1.500000E+12");
        assert_eq!(e13(0.0), "0.0");
    }
}
