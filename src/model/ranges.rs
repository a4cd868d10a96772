//! Real fields outside what double precision can carry through an analysis, refused at the
//! card and field: magnitudes above [`MAX_MAGNITUDE`] (their squares, and products such as
//! stiffness x displacement, overflow 1.8e308), and subnormal values (below 2.2e-308, where
//! precision is lost and reciprocals overflow) of quantities that scale a stiffness or a
//! mass. Zero stays legal where NASTRAN allows it (PBAR A = 0 or J = 0, MAT1 E blank, a
//! CELAS2 K = 0); the checks on the solution catch what these bounds cannot (products of
//! in-range values that still overflow).
//!
//! Codes: E2010 magnitude above 1e150, E2011 subnormal stiffness, mass or section value.

use crate::deck::{Deck, Located};
use crate::diag::{Diagnostic, Diagnostics};

/// Largest |value| accepted in a real field: 1e150 squared is 1e300, still finite.
pub const MAX_MAGNITUDE: f64 = 1e150;

/// What a field must satisfy beyond [`MAX_MAGNITUDE`].
#[derive(Clone, Copy, PartialEq, Eq)]
enum Rule {
    /// Only the magnitude bound (coordinates, loads, ratios).
    Magnitude,
    /// Also not subnormal: a modulus, thickness, section value, stiffness or mass.
    Scale,
}

struct Checker<'d> {
    diags: &'d mut Diagnostics,
}

impl Checker<'_> {
    #[allow(clippy::too_many_arguments)]
    fn check<T>(
        &mut self,
        card: &str,
        id: u32,
        loc: &Located<T>,
        n: usize,
        name: &str,
        v: f64,
        rule: Rule,
    ) {
        let span = loc.field_span(n);
        if v.abs() > MAX_MAGNITUDE {
            self.diags.push(
                Diagnostic::error(
                    "E2010",
                    format!(
                        "{card} {id} field {n} ({name}): |{v:e}| exceeds {MAX_MAGNITUDE:e}: \
                         squares and stiffness x displacement products overflow double \
                         precision (1.8e308)"
                    ),
                )
                .with_span(span)
                .with_card(card)
                .with_field(name, n as u32)
                .with_help("check the units; no physical input needs a magnitude above 1e150"),
            );
        } else if rule == Rule::Scale && v != 0.0 && v.abs() < f64::MIN_POSITIVE {
            self.diags.push(
                Diagnostic::error(
                    "E2011",
                    format!(
                        "{card} {id} field {n} ({name}): {v:e} is subnormal (below 2.2e-308): \
                         it carries almost no precision and its reciprocal overflows"
                    ),
                )
                .with_span(span)
                .with_card(card)
                .with_field(name, n as u32)
                .with_help("use 0. if the value is meant to be zero, otherwise check the units"),
            );
        }
    }
    #[allow(clippy::too_many_arguments)]
    fn opt<T>(
        &mut self,
        card: &str,
        id: u32,
        loc: &Located<T>,
        n: usize,
        name: &str,
        v: Option<f64>,
        rule: Rule,
    ) {
        if let Some(v) = v {
            self.check(card, id, loc, n, name, v, rule);
        }
    }
}

/// Check the real fields of `deck` that enter the stiffness, mass and load arithmetic.
pub fn check(deck: &Deck, diags: &mut Diagnostics) {
    use Rule::{Magnitude as M, Scale as S};
    let b = &deck.bulk;
    let mut c = Checker { diags };
    for g in &b.grids {
        for (k, x) in g.x.iter().enumerate() {
            c.check("GRID", g.id.0, g, 4 + k, &format!("X{}", k + 1), *x, M);
        }
    }
    for s in &b.coords {
        let name = s.kind.card_name();
        for (p, pts, first) in [("A", &s.a, 4), ("B", &s.b, 7), ("C", &s.c, 10)] {
            for (k, x) in pts.iter().enumerate() {
                c.check(name, s.cid.0, s, first + k, &format!("{p}{}", k + 1), *x, M);
            }
        }
    }
    for m in &b.mat1s {
        let id = m.mid.0;
        c.opt("MAT1", id, m, 3, "E", m.e, S);
        c.opt("MAT1", id, m, 4, "G", m.g, S);
        c.opt("MAT1", id, m, 5, "NU", m.nu, M);
        c.check("MAT1", id, m, 6, "RHO", m.rho, S);
    }
    for p in &b.pbars {
        let id = p.pid.0;
        for (n, name, v) in [
            (4, "A", p.a),
            (5, "I1", p.i1),
            (6, "I2", p.i2),
            (7, "J", p.j),
        ] {
            c.check("PBAR", id, p, n, name, v, S);
        }
        c.check("PBAR", id, p, 8, "NSM", p.nsm, S);
    }
    for p in &b.pbeams {
        let id = p.pid.0;
        for (n, name, v) in [
            (4, "A", p.a),
            (5, "I1", p.i1),
            (6, "I2", p.i2),
            (7, "I12", p.i12),
            (8, "J", p.j),
        ] {
            c.check("PBEAM", id, p, n, name, v, S);
        }
    }
    for p in &b.pelas {
        c.check("PELAS", p.pid.0, p, 3, "K", p.k, S);
    }
    for p in &b.pshells {
        c.opt("PSHELL", p.pid.0, p, 4, "T", p.t, S);
        c.check("PSHELL", p.pid.0, p, 6, "12I/T**3", p.bending_ratio, S);
        c.check("PSHELL", p.pid.0, p, 8, "TS/T", p.ts_t, S);
    }
    for p in &b.pplanes {
        c.opt("PPLANE", p.pid.0, p, 4, "T", p.t, S);
    }
    for p in &b.pgaps {
        let id = p.pid.0;
        c.check("PGAP", id, p, 3, "U0", p.u0, M);
        c.check("PGAP", id, p, 4, "F0", p.f0, M);
        c.opt("PGAP", id, p, 5, "KA", p.ka, S);
        c.opt("PGAP", id, p, 6, "KB", p.kb, S);
        c.opt("PGAP", id, p, 7, "KT", p.kt, S);
    }
    for e in &b.celas2s {
        c.check("CELAS2", e.eid.0, e, 3, "K", e.k, S);
    }
    for e in &b.conm2s {
        let id = e.eid.0;
        c.check("CONM2", id, e, 5, "M", e.m, S);
        for (k, x) in e.x.iter().enumerate() {
            c.check("CONM2", id, e, 6 + k, &format!("X{}", k + 1), *x, M);
        }
        let names = ["I11", "I21", "I22", "I31", "I32", "I33"];
        for (k, x) in e.inertia.iter().enumerate() {
            c.check("CONM2", id, e, 10 + k, names[k], *x, S);
        }
    }
    for s in &b.spcs {
        c.check("SPC", s.sid.0, s, 5, "D", s.value, M);
    }
    for f in b.forces.iter().chain(&b.moments) {
        let card = if f.moment { "MOMENT" } else { "FORCE" };
        c.check(
            card,
            f.sid.0,
            f,
            5,
            if f.moment { "M" } else { "F" },
            f.scale,
            M,
        );
        for (k, x) in f.n.iter().enumerate() {
            c.check(card, f.sid.0, f, 6 + k, &format!("N{}", k + 1), *x, M);
        }
    }
    for l in &b.loads {
        c.check("LOAD", l.sid.0, l, 3, "S", l.scale, M);
        for (k, (s, _)) in l.terms.iter().enumerate() {
            c.check("LOAD", l.sid.0, l, 4 + 2 * k, &format!("S{}", k + 1), *s, M);
        }
    }
    for g in &b.gravs {
        c.check("GRAV", g.sid.0, g, 4, "A", g.a, M);
        for (k, x) in g.n.iter().enumerate() {
            c.check("GRAV", g.sid.0, g, 5 + k, &format!("N{}", k + 1), *x, M);
        }
    }
    for p in &b.ploads {
        c.check("PLOAD", p.sid.0, p, 3, "P", p.p, M);
    }
    for p in &b.pload2s {
        c.check("PLOAD2", p.sid.0, p, 3, "P", p.p, M);
    }
    for p in &b.pload4s {
        for (k, x) in p.p.iter().enumerate() {
            c.check("PLOAD4", p.sid.0, p, 4 + k, &format!("P{}", k + 1), *x, M);
        }
        if let Some(n) = p.n {
            for (k, x) in n.iter().enumerate() {
                c.check("PLOAD4", p.sid.0, p, 11 + k, &format!("N{}", k + 1), *x, M);
            }
        }
    }
    for e in b.ctria3s.iter() {
        for (k, t) in e.t.iter().enumerate() {
            c.opt("CTRIA3", e.eid.0, e, 12 + k, &format!("T{}", k + 1), *t, S);
        }
    }
    for e in b.cquad4s.iter() {
        for (k, t) in e.t.iter().enumerate() {
            c.opt("CQUAD4", e.eid.0, e, 12 + k, &format!("T{}", k + 1), *t, S);
        }
    }
    for e in &b.cbars {
        for (k, x) in e.wa.iter().chain(&e.wb).enumerate() {
            c.check("CBAR", e.eid.0, e, 12 + k, "offset", *x, M);
        }
    }
    for e in &b.cbeams {
        for (k, x) in e.wa.iter().chain(&e.wb).enumerate() {
            c.check("CBEAM", e.eid.0, e, 12 + k, "offset", *x, M);
        }
    }
}
