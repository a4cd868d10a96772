//! Deck -> model: duplicate ids, cross-references, coordinate systems to basic, properties and
//! materials into elements, SPC and load sets combined, subcases checked. Every problem is
//! collected; the model is returned only when there is none.
//!
//! Codes: E2001 duplicate id, E2002 missing coordinate system, E2003 coordinate system cycle or
//! degenerate definition, E2004 missing GRID, E2005 missing or wrong property, E2006 missing
//! material or bad material data, E2007 missing set, E2008 bad element definition, E2009 bad
//! case control reference, W2001 material constants derived from the MAT1 rule, W2002
//! unsupported option ignored by NASTRAN too, W2003 NLPARM fields without effect, W2004
//! PSOLID IN = 2/3 without ISOP=FULL integrated fully (no reduced shear).

use super::coord::{CoordError, CoordKind, CoordSystem};
use super::*;
use crate::deck::{self, Deck, Located};
use crate::diag::{Diagnostic, Diagnostics, Span};
use crate::ids::{MatId, PropId};
use std::collections::{BTreeSet, HashSet};

struct Ctx<'a> {
    deck: &'a Deck,
    diags: Diagnostics,
    model: Model,
    mats: HashMap<MatId, (Isotropic, Span)>,
    /// MAT1 ids that were defined but rejected (their error is already reported).
    bad_mats: HashSet<MatId>,
    /// Properties whose material references failed (reported once, at the property).
    bad_props: HashSet<PropId>,
    props: HashMap<PropId, (Prop<'a>, Span)>,
    /// PSOLIDs already warned about (W2004, once per PSOLID).
    warned_reduced_shear: HashSet<PropId>,
}

#[derive(Clone, Copy)]
enum Prop<'a> {
    Solid(&'a deck::Psolid),
    Bar(&'a deck::Pbar),
    Beam(&'a deck::Pbeam),
    Elas(&'a deck::Pelas),
    Shell(&'a deck::Pshell),
    Plane(&'a deck::Pplane),
    Gap(&'a deck::Pgap),
}

impl Prop<'_> {
    fn card(&self) -> &'static str {
        match self {
            Prop::Solid(_) => "PSOLID",
            Prop::Bar(_) => "PBAR",
            Prop::Beam(_) => "PBEAM",
            Prop::Elas(_) => "PELAS",
            Prop::Shell(_) => "PSHELL",
            Prop::Plane(_) => "PPLANE",
            Prop::Gap(_) => "PGAP",
        }
    }
}

/// Build the model. Returns `None` when any error was found (all of them are in the
/// diagnostics).
pub fn build_model(deck: &Deck) -> (Option<Model>, Diagnostics) {
    let mut cx = Ctx {
        deck,
        diags: Diagnostics::new(),
        model: Model::default(),
        mats: HashMap::new(),
        bad_mats: HashSet::new(),
        bad_props: HashSet::new(),
        props: HashMap::new(),
        warned_reduced_shear: HashSet::new(),
    };
    cx.model.title = deck.case.defaults.title.clone().unwrap_or_default();
    cx.model.sol = deck.exec.sol.map(|s| match s {
        deck::Sol::Statics => Sol::Statics,
        deck::Sol::Modes => Sol::Modes,
        deck::Sol::NonlinearStatics => Sol::Nonlinear,
    });
    super::ranges::check(deck, &mut cx.diags);
    cx.params();
    cx.coords();
    cx.grids();
    cx.materials();
    cx.properties();
    cx.elements();
    cx.spcs();
    cx.loads();
    cx.methods();
    cx.subcases();
    let Ctx { diags, model, .. } = cx;
    if diags.has_errors() {
        (None, diags)
    } else {
        (Some(model), diags)
    }
}

fn err(code: &'static str, card: &str, span: Span, msg: String) -> Diagnostic {
    Diagnostic::error(code, msg).with_span(span).with_card(card)
}

impl<'a> Ctx<'a> {
    fn push(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    fn params(&mut self) {
        for p in &self.deck.bulk.params {
            match &p.card {
                deck::Param::AutoSpc(v) => self.model.params.autospc = *v,
                deck::Param::WtMass(v) => self.model.params.wtmass = *v,
                deck::Param::CoupMass(v) => self.model.params.coupmass = Some(*v),
                deck::Param::Other { .. } => {}
            }
        }
    }

    fn coords(&mut self) {
        let mut defs: HashMap<CoordId, &Located<deck::Cord2>> = HashMap::new();
        for c in &self.deck.bulk.coords {
            if c.cid.0 == 0 {
                let d = err(
                    "E2001",
                    c.kind.card_name(),
                    c.field_span(2),
                    "coordinate system 0 is the basic system and cannot be redefined".into(),
                );
                self.push(d);
                continue;
            }
            if let Some(prev) = defs.get(&c.cid) {
                let (line, file) = (prev.span.line, prev.span.file);
                let d = err(
                    "E2001",
                    c.kind.card_name(),
                    c.field_span(2),
                    format!("duplicate coordinate system id {}", c.cid),
                )
                .with_note(format!("first defined at line {line} of file {}", file.0));
                self.push(d);
                continue;
            }
            defs.insert(c.cid, c);
        }
        self.model.coords.insert(CoordId(0), CoordSystem::basic());
        let mut ids: Vec<CoordId> = defs.keys().copied().collect();
        ids.sort();
        for id in ids {
            let mut chain = Vec::new();
            self.resolve_coord(id, &defs, &mut chain);
        }
    }

    fn resolve_coord(
        &mut self,
        id: CoordId,
        defs: &HashMap<CoordId, &'a Located<deck::Cord2>>,
        chain: &mut Vec<CoordId>,
    ) -> Option<CoordSystem> {
        if let Some(c) = self.model.coords.get(&id) {
            return Some(*c);
        }
        let c = *defs.get(&id)?;
        if chain.contains(&id) {
            let path: Vec<String> = chain.iter().map(|c| c.to_string()).collect();
            let d = err(
                "E2003",
                c.kind.card_name(),
                c.field_span(3),
                format!(
                    "coordinate system {} refers to itself through RID: {} -> {}",
                    id,
                    path.join(" -> "),
                    id
                ),
            );
            self.push(d);
            return None;
        }
        chain.push(id);
        let rid = c.rid;
        let reference = if rid.0 == 0 {
            Some(CoordSystem::basic())
        } else if defs.contains_key(&rid) {
            self.resolve_coord(rid, defs, chain)
        } else {
            let d = err(
                "E2002",
                c.kind.card_name(),
                c.field_span(3),
                format!(
                    "{} {} field 3 (RID): coordinate system {} is not defined",
                    c.kind.card_name(),
                    id,
                    rid
                ),
            );
            self.push(d);
            None
        };
        chain.pop();
        let reference = reference?;
        let kind = match c.kind {
            deck::CoordKind::Rectangular => CoordKind::Rectangular,
            deck::CoordKind::Cylindrical => CoordKind::Cylindrical,
            deck::CoordKind::Spherical => CoordKind::Spherical,
        };
        let (a, b, cc) = (
            reference.to_basic(c.a),
            reference.to_basic(c.b),
            reference.to_basic(c.c),
        );
        match CoordSystem::from_points(kind, a, b, cc) {
            Ok(cs) => {
                self.model.coords.insert(id, cs);
                Some(cs)
            }
            Err(e) => {
                let field = match e {
                    CoordError::ZeroZAxis => 7,
                    CoordError::CollinearC => 10,
                };
                let d = err(
                    "E2003",
                    c.kind.card_name(),
                    c.field_span(field),
                    format!("{} {}: {e}", c.kind.card_name(), id),
                );
                self.push(d);
                None
            }
        }
    }

    fn coord(
        &mut self,
        id: CoordId,
        card: &str,
        owner: &str,
        span: Span,
        field: &str,
    ) -> Option<CoordSystem> {
        match self.model.coords.get(&id) {
            Some(c) => Some(*c),
            None => {
                // A system that failed to resolve already has its own error.
                let defined = self.deck.bulk.coords.iter().any(|c| c.cid == id);
                if !defined {
                    let d = err(
                        "E2002",
                        card,
                        span,
                        format!("{owner} field {field}: coordinate system {id} is not defined"),
                    );
                    self.push(d);
                }
                None
            }
        }
    }

    fn grids(&mut self) {
        let mut seen: HashMap<GridId, Span> = HashMap::new();
        let mut grids: Vec<&Located<deck::Grid>> = Vec::new();
        for g in &self.deck.bulk.grids {
            if let Some(first) = seen.get(&g.id) {
                let d = err(
                    "E2001",
                    "GRID",
                    g.field_span(2),
                    format!("duplicate GRID id {}", g.id),
                )
                .with_note(format!("first defined at line {}", first.line));
                self.push(d);
                continue;
            }
            seen.insert(g.id, g.field_span(2));
            grids.push(g);
        }
        grids.sort_by_key(|g| g.id);
        for g in grids {
            let owner = format!("GRID {}", g.id);
            let x = match self.coord(g.cp, "GRID", &owner, g.field_span(3), "3 (CP)") {
                Some(cs) => cs.to_basic(g.x),
                None => Vector3::from(g.x),
            };
            let frame = if g.cd.0 == 0 {
                None
            } else {
                self.coord(g.cd, "GRID", &owner, g.field_span(7), "7 (CD)")
                    .map(|cs| cs.frame_at(&x))
            };
            let idx = NodeIdx(self.model.nodes.len() as u32);
            self.model.node_of.insert(g.id, idx);
            self.model.nodes.push(Node {
                id: g.id,
                x,
                cd: g.cd,
                frame,
                ps: g.ps.map_or(0, |c| c.0),
                ncomp: 6,
                span: Some(g.span),
            });
        }
    }

    /// Node of a grid referenced by `card id` field `n` (`fname`), or an error.
    fn node(
        &mut self,
        g: GridId,
        card: &str,
        id: u32,
        loc: Span,
        n: usize,
        fname: &str,
    ) -> Option<NodeIdx> {
        match self.model.node_of.get(&g) {
            Some(i) => Some(*i),
            None => {
                let d = err(
                    "E2004",
                    card,
                    loc,
                    format!(
                        "GRID {g}, required by {card} {id} field {n} ({fname}), is not defined"
                    ),
                )
                .with_field(fname, n as u32);
                self.push(d);
                None
            }
        }
    }

    fn materials(&mut self) {
        for m in &self.deck.bulk.mat1s {
            if let Some((_, first)) = self.mats.get(&m.mid) {
                let d = err(
                    "E2001",
                    "MAT1",
                    m.field_span(2),
                    format!("duplicate MAT1 id {}", m.mid),
                )
                .with_note(format!("first defined at line {}", first.line));
                self.push(d);
                continue;
            }
            // QRG MAT1 remark: any two of E, G, NU determine the third; E or G alone sets the
            // other two to 0.
            let (e, g, nu) = match (m.e, m.g, m.nu) {
                (Some(e), Some(g), Some(nu)) => (e, g, nu),
                (Some(e), Some(g), None) => (e, g, e / (2.0 * g) - 1.0),
                (Some(e), None, Some(nu)) => (e, e / (2.0 * (1.0 + nu)), nu),
                (None, Some(g), Some(nu)) => (2.0 * (1.0 + nu) * g, g, nu),
                (Some(e), None, None) => {
                    self.push(Diagnostic::warning("W2001", format!("MAT1 {}: only E given, so G = 0 and NU = 0 (QRG rule); beams and shells get no shear or torsion stiffness", m.mid)).with_span(m.field_span(2)).with_card("MAT1"));
                    (e, 0.0, 0.0)
                }
                (None, Some(g), None) => (0.0, g, 0.0),
                _ => {
                    let d = err(
                        "E2006",
                        "MAT1",
                        m.field_span(3),
                        format!("MAT1 {}: E and G cannot both be blank", m.mid),
                    );
                    self.push(d);
                    self.bad_mats.insert(m.mid);
                    continue;
                }
            };
            if !(nu > -1.0 && nu < 0.5) && e > 0.0 {
                let d = err(
                    "E2006",
                    "MAT1",
                    m.field_span(5),
                    format!("MAT1 {}: Poisson's ratio {nu} outside (-1, 0.5)", m.mid),
                );
                self.push(d);
                self.bad_mats.insert(m.mid);
                continue;
            }
            self.mats.insert(
                m.mid,
                (
                    Isotropic {
                        e,
                        g,
                        nu,
                        rho: m.rho,
                    },
                    m.span,
                ),
            );
        }
    }

    fn properties(&mut self) {
        let b = &self.deck.bulk;
        let mut all: Vec<(PropId, Prop<'a>, Span, Span)> = Vec::new();
        all.extend(
            b.psolids
                .iter()
                .map(|p| (p.pid, Prop::Solid(&p.card), p.span, p.field_span(2))),
        );
        all.extend(
            b.pbars
                .iter()
                .map(|p| (p.pid, Prop::Bar(&p.card), p.span, p.field_span(2))),
        );
        all.extend(
            b.pbeams
                .iter()
                .map(|p| (p.pid, Prop::Beam(&p.card), p.span, p.field_span(2))),
        );
        all.extend(
            b.pelas
                .iter()
                .map(|p| (p.pid, Prop::Elas(&p.card), p.span, p.field_span(2))),
        );
        all.extend(
            b.pshells
                .iter()
                .map(|p| (p.pid, Prop::Shell(&p.card), p.span, p.field_span(2))),
        );
        all.extend(
            b.pplanes
                .iter()
                .map(|p| (p.pid, Prop::Plane(&p.card), p.span, p.field_span(2))),
        );
        all.extend(
            b.pgaps
                .iter()
                .map(|p| (p.pid, Prop::Gap(&p.card), p.span, p.field_span(2))),
        );
        for (pid, p, span, idspan) in all {
            if let Some((q, first)) = self.props.get(&pid) {
                let d = err(
                    "E2001",
                    p.card(),
                    idspan,
                    format!(
                        "duplicate property id {pid} ({} and {})",
                        q.card(),
                        p.card()
                    ),
                )
                .with_note(format!("first defined at line {}", first.line));
                self.push(d);
                continue;
            }
            self.props.insert(pid, (p, span));
        }
        // Material references of every property, reported once at the property's field.
        let mut checks: Vec<(PropId, &'static str, MatId, Span, &'static str)> = Vec::new();
        for p in &b.psolids {
            checks.push((p.pid, "PSOLID", p.mid, p.field_span(3), "3 (MID)"));
        }
        for p in &b.pbars {
            checks.push((p.pid, "PBAR", p.mid, p.field_span(3), "3 (MID)"));
        }
        for p in &b.pbeams {
            checks.push((p.pid, "PBEAM", p.mid, p.field_span(3), "3 (MID)"));
        }
        for p in &b.pplanes {
            checks.push((p.pid, "PPLANE", p.mid, p.field_span(3), "3 (MID)"));
        }
        for p in &b.pshells {
            for (m, f, name) in [
                (p.mid1, 3, "3 (MID1)"),
                (p.mid2, 5, "5 (MID2)"),
                (p.mid3, 7, "7 (MID3)"),
            ] {
                if let Some(m) = m {
                    checks.push((p.pid, "PSHELL", m, p.field_span(f), name));
                }
            }
        }
        for (pid, card, mid, span, field) in checks {
            if self.mats.contains_key(&mid) {
                continue;
            }
            self.bad_props.insert(pid);
            if self.bad_mats.contains(&mid) {
                continue;
            }
            let d = err(
                "E2006",
                card,
                span,
                format!("{card} {pid} field {field}: MAT1 {mid} is not defined"),
            );
            self.push(d);
        }
    }

    /// Material of a property; missing or invalid materials were reported once, at the
    /// property (see `properties`), so this is silent.
    fn material(&mut self, mid: MatId) -> Option<Isotropic> {
        self.mats.get(&mid).map(|(m, _)| *m)
    }

    /// Property of an element, checked to be of an accepted kind.
    fn prop(
        &mut self,
        pid: PropId,
        card: &str,
        id: u32,
        loc: Span,
        want: &str,
    ) -> Option<Prop<'a>> {
        match self.props.get(&pid) {
            Some((p, _)) if want.split('|').any(|w| w == p.card()) => Some(*p),
            Some((p, _)) => {
                let d = err(
                    "E2005",
                    card,
                    loc,
                    format!(
                        "{card} {id} field 3 (PID): property {pid} is a {}, but {card} needs {}",
                        p.card(),
                        want.replace('|', " or ")
                    ),
                );
                self.push(d);
                None
            }
            None => {
                let d = err(
                    "E2005",
                    card,
                    loc,
                    format!(
                        "{card} {id} field 3 (PID): {} {pid} is not defined",
                        want.replace('|', "/")
                    ),
                )
                .with_field("PID", 3);
                self.push(d);
                None
            }
        }
    }

    fn add_element(
        &mut self,
        id: ElemId,
        card: &'static str,
        kind: ElementKind,
        span: Span,
        seen: &mut HashMap<ElemId, Span>,
    ) {
        if let Some(first) = seen.get(&id) {
            let d = err(
                "E2001",
                card,
                span,
                format!("duplicate element id {id} ({card})"),
            )
            .with_note(format!("first defined at line {}", first.line));
            self.push(d);
            return;
        }
        seen.insert(id, span);
        self.model.elements.push(Element {
            id,
            card,
            kind,
            span: Some(span),
        });
    }

    fn nodes_of(
        &mut self,
        grids: &[GridId],
        first_field: usize,
        names: &dyn Fn(usize) -> String,
        card: &str,
        id: u32,
        loc: &dyn Fn(usize) -> Span,
    ) -> Option<Vec<NodeIdx>> {
        let mut out = Vec::with_capacity(grids.len());
        let mut ok = true;
        for (k, g) in grids.iter().enumerate() {
            let n = first_field + k;
            match self.node(*g, card, id, loc(n), n, &names(k)) {
                Some(i) => out.push(i),
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        let distinct: HashSet<NodeIdx> = out.iter().copied().collect();
        if distinct.len() != out.len() {
            let d = err(
                "E2008",
                card,
                loc(first_field),
                format!("{card} {id}: a grid appears more than once in the connectivity"),
            );
            self.push(d);
            return None;
        }
        Some(out)
    }

    fn elements(&mut self) {
        let b = &self.deck.bulk;
        let mut seen: HashMap<ElemId, Span> = HashMap::new();
        let gname = |k: usize| format!("G{}", k + 1);
        for e in &b.chexas {
            let nodes = self.nodes_of(&e.nodes, 4, &gname, "CHEXA", e.eid.0, &|n| e.field_span(n));
            self.solid(
                e,
                e.eid,
                e.pid,
                "CHEXA",
                SolidShape::Hexa8,
                nodes,
                &mut seen,
            );
        }
        for e in &b.cpentas {
            let nodes = self.nodes_of(&e.nodes, 4, &gname, "CPENTA", e.eid.0, &|n| e.field_span(n));
            self.solid(
                e,
                e.eid,
                e.pid,
                "CPENTA",
                SolidShape::Penta6,
                nodes,
                &mut seen,
            );
        }
        for e in &b.ctetras {
            let mut g: Vec<GridId> = e.nodes.to_vec();
            let shape = match e.midside {
                Some(m) => {
                    g.extend_from_slice(&m);
                    SolidShape::Tetra10
                }
                None => SolidShape::Tetra4,
            };
            let nodes = self.nodes_of(&g, 4, &gname, "CTETRA", e.eid.0, &|n| e.field_span(n));
            self.solid(e, e.eid, e.pid, "CTETRA", shape, nodes, &mut seen);
        }
        for e in &b.cbars {
            self.bar(e, &e.card.clone().into(), "CBAR", false, &mut seen);
        }
        for e in &b.cbeams {
            self.bar(e, &e.card.clone().into(), "CBEAM", true, &mut seen);
        }
        for e in &b.conm2s {
            self.conm2(e, &mut seen);
        }
        for e in &b.celas1s {
            let k = match self.prop(e.pid, "CELAS1", e.eid.0, e.field_span(3), "PELAS") {
                Some(Prop::Elas(p)) => Some((p.k, p.ge, p.s.unwrap_or(0.0))),
                _ => None,
            };
            let dofs = self.spring_dofs("CELAS1", e.eid.0, e, e.end1, e.end2);
            if let (Some((k, ge, s)), Some(dofs)) = (k, dofs) {
                self.add_element(
                    e.eid,
                    "CELAS1",
                    ElementKind::Spring { dofs, k, ge, s },
                    e.span,
                    &mut seen,
                );
            }
        }
        for e in &b.celas2s {
            if let Some(dofs) = self.spring_dofs("CELAS2", e.eid.0, e, e.end1, e.end2) {
                let kind = ElementKind::Spring {
                    dofs,
                    k: e.k,
                    ge: e.ge,
                    s: e.s.unwrap_or(0.0),
                };
                self.add_element(e.eid, "CELAS2", kind, e.span, &mut seen);
            }
        }
        for e in &b.genels {
            self.genel(e, &mut seen);
        }
        for e in &b.ctria3s {
            let g = e.nodes.to_vec();
            self.shell(
                e, e.eid, e.pid, "CTRIA3", &g, &e.theta, e.zoffs, e.tflag, &e.t, &mut seen,
            );
        }
        for e in &b.cquad4s {
            let g = e.nodes.to_vec();
            self.shell(
                e, e.eid, e.pid, "CQUAD4", &g, &e.theta, e.zoffs, e.tflag, &e.t, &mut seen,
            );
        }
        for e in &b.ctria6s {
            match e.midside.iter().copied().collect::<Option<Vec<GridId>>>() {
                Some(m) => {
                    let mut g = e.nodes.to_vec();
                    g.extend(m);
                    self.shell(
                        e, e.eid, e.pid, "CTRIA6", &g, &e.theta, e.zoffs, e.tflag, &e.t, &mut seen,
                    );
                }
                None => {
                    let d = err(
                        "E2008",
                        "CTRIA6",
                        e.field_span(6),
                        format!(
                            "CTRIA6 {}: all three mid-side grids (G4-G6) are required",
                            e.eid
                        ),
                    );
                    self.push(d);
                }
            }
        }
        for e in &b.cquad8s {
            match e.midside.iter().copied().collect::<Option<Vec<GridId>>>() {
                Some(m) => {
                    let mut g = e.nodes.to_vec();
                    g.extend(m);
                    self.shell(
                        e, e.eid, e.pid, "CQUAD8", &g, &e.theta, e.zoffs, e.tflag, &e.t, &mut seen,
                    );
                }
                None => {
                    let d = err(
                        "E2008",
                        "CQUAD8",
                        e.field_span(8),
                        format!(
                            "CQUAD8 {}: all four mid-side grids (G5-G8) are required",
                            e.eid
                        ),
                    );
                    self.push(d);
                }
            }
        }
        for e in &b.plane_elements {
            let card = plane_card_name(e.card.kind);
            let nodes = self.nodes_of(&e.nodes, 4, &gname, card, e.eid.0, &|n| e.field_span(n));
            let prop = self.prop(e.pid, card, e.eid.0, e.field_span(3), "PPLANE");
            if let (Some(nodes), Some(Prop::Plane(p))) = (nodes, prop) {
                if let Some(mat) = self.material(p.mid) {
                    let plane_strain = matches!(
                        e.card.kind,
                        deck::PlaneCard::Cplstn3
                            | deck::PlaneCard::Cplstn4
                            | deck::PlaneCard::Cplstn6
                            | deck::PlaneCard::Cplstn8
                    );
                    // Plane strain is per unit thickness unless T is given (MSC convention).
                    let t = p.t.unwrap_or(1.0);
                    self.add_element(
                        e.eid,
                        card,
                        ElementKind::Plane {
                            nodes,
                            mat,
                            t,
                            plane_strain,
                        },
                        e.span,
                        &mut seen,
                    );
                }
            }
        }
        for e in &b.cgaps {
            self.gap(e, &mut seen);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn solid<T>(
        &mut self,
        e: &Located<T>,
        eid: ElemId,
        pid: PropId,
        card: &'static str,
        shape: SolidShape,
        nodes: Option<Vec<NodeIdx>>,
        seen: &mut HashMap<ElemId, Span>,
    ) {
        let prop = self.prop(pid, card, eid.0, e.field_span(3), "PSOLID");
        let (Some(nodes), Some(Prop::Solid(p))) = (nodes, prop) else {
            return;
        };
        let Some(mat) = self.material(p.mid) else {
            return;
        };
        let formulation = self.solid_formulation(pid, p, shape);
        self.add_element(
            eid,
            card,
            ElementKind::Solid {
                shape,
                nodes,
                mat,
                formulation,
            },
            e.span,
            seen,
        );
    }

    /// CHEXA formulation from PSOLID IN and ISOP (MSC QRG PSOLID remarks): IN blank or
    /// BUBBLE -> incompatible modes (MSC's bubble functions) unless ISOP=FULL; IN=2 -> 2x2x2
    /// Gauss; IN=3 -> 3x3x3 Gauss. MSC integrates IN=2/3 with ISOP blank or REDUCED by
    /// "reduced shear", which gearfe does not have: it uses full Gauss integration, as
    /// NASTRAN-95 CIHEX1 and CalculiX C3D8 do, and says so once per PSOLID (W2004). CPENTA
    /// and CTETRA have one formulation each (IN and ISOP have no effect on them); CPENTA
    /// gets the warning too, since MSC would reduce its shear integration as well.
    fn solid_formulation(
        &mut self,
        pid: PropId,
        p: &deck::Psolid,
        shape: SolidShape,
    ) -> SolidFormulation {
        use deck::{Isop, SolidIntegration as In};
        let full = p.isop == Some(Isop::Full);
        if !full
            && matches!(shape, SolidShape::Hexa8 | SolidShape::Penta6)
            && matches!(p.integration, Some(In::Two | In::Three))
            && self.warned_reduced_shear.insert(pid)
        {
            let field = self
                .deck
                .bulk
                .psolids
                .iter()
                .find(|q| q.pid == pid)
                .map(|q| q.field_span(5));
            let n = if p.integration == Some(In::Three) {
                3
            } else {
                2
            };
            let d = Diagnostic::warning(
                "W2004",
                format!(
                    "PSOLID {pid}: IN = {n} with ISOP blank or REDUCED selects \"reduced shear\" \
                     integration in MSC Nastran, which gearfe does not have; it integrates fully \
                     instead: CHEXA by {n}x{n}x{n} Gauss points (the element of NASTRAN-95 CIHEX1 \
                     and CalculiX C3D8), CPENTA by its 3 x 2-point rule"
                ),
            )
            .with_card("PSOLID")
            .with_field("IN", 5)
            .with_help(
                "ISOP = FULL asks for full integration and silences this warning; IN blank \
                 (or BUBBLE) selects the incompatible-mode CHEXA (MSC's default, CalculiX C3D8I)",
            )
            .with_span_opt(field);
            self.push(d);
        }
        // Only the hexa kernel reads the formulation.
        match (p.integration, full) {
            (Some(In::Three), _) => SolidFormulation::Full3,
            (Some(In::Two), _) | (_, true) => SolidFormulation::Full,
            _ => SolidFormulation::IncompatibleModes,
        }
    }

    fn bar<T>(
        &mut self,
        loc: &Located<T>,
        e: &BarCard,
        card: &'static str,
        beam: bool,
        seen: &mut HashMap<ElemId, Span>,
    ) {
        let id = e.eid.0;
        let na = self.node(e.ga, card, id, loc.field_span(4), 4, "GA");
        let nb = self.node(e.gb, card, id, loc.field_span(5), 5, "GB");
        let want = if beam { "PBEAM|PBAR" } else { "PBAR" };
        let prop = self.prop(e.pid, card, id, loc.field_span(3), want);
        let (Some(na), Some(nb), Some(prop)) = (na, nb, prop) else {
            return;
        };
        if na == nb {
            let d = err(
                "E2008",
                card,
                loc.field_span(5),
                format!("{card} {id}: GA and GB are the same grid"),
            );
            self.push(d);
            return;
        }
        let (mid, section) = match prop {
            Prop::Bar(p) => (
                p.mid,
                BarSection {
                    a: p.a,
                    i1: p.i1,
                    i2: p.i2,
                    i12: p.i12,
                    j: p.j,
                    k1: p.k1,
                    k2: p.k2,
                    nsm: p.nsm,
                },
            ),
            Prop::Beam(p) => (
                p.mid,
                BarSection {
                    a: p.a,
                    i1: p.i1,
                    i2: p.i2,
                    i12: p.i12,
                    j: p.j,
                    k1: p.k1,
                    k2: p.k2,
                    nsm: p.nsm,
                },
            ),
            _ => return,
        };
        let Some(mat) = self.material(mid) else {
            return;
        };
        let offt: Vec<char> = if e.offt.is_empty() {
            "GGG".chars().collect()
        } else {
            e.offt.to_ascii_uppercase().chars().collect()
        };
        if offt.len() != 3 || offt.iter().any(|c| !matches!(c, 'G' | 'B')) {
            let d = err("E2008", card, loc.field_span(9), format!("{card} {id} field 9 (OFFT): \"{}\" is not supported (use GGG, BGG, GGB, BGB, ...: G = displacement system of the grid, B = basic; element-system offsets O are not supported)", e.offt));
            self.push(d);
            return;
        }
        let (xa, xb) = (self.model.node(na).x, self.model.node(nb).x);
        let (fa, fb) = (self.model.node(na).frame, self.model.node(nb).frame);
        let in_frame = |letter: char, f: Option<Matrix3<f64>>, v: [f64; 3]| -> Vector3<f64> {
            let v = Vector3::from(v);
            match (letter, f) {
                ('G', Some(t)) => t * v,
                _ => v,
            }
        };
        let v = match &e.orientation {
            deck::Orientation::Vector(v) => in_frame(offt[0], fa, *v),
            deck::Orientation::Grid(g0) => {
                match self.node(*g0, card, id, loc.field_span(6), 6, "G0") {
                    Some(n0) => self.model.node(n0).x - xa,
                    None => return,
                }
            }
        };
        let wa = in_frame(offt[1], fa, e.wa);
        let wb = in_frame(offt[2], fb, e.wb);
        let axis = (xb + wb) - (xa + wa);
        if v.norm() == 0.0 || axis.cross(&v).norm() <= 1e-9 * axis.norm() * v.norm() {
            let d = err(
                "E2008",
                card,
                loc.field_span(6),
                format!("{card} {id}: orientation vector is zero or parallel to the element axis"),
            );
            self.push(d);
            return;
        }
        let pins = [e.pa.map_or(0, |c| c.0), e.pb.map_or(0, |c| c.0)];
        self.add_element(
            e.eid,
            card,
            ElementKind::Bar {
                nodes: [na, nb],
                mat,
                section,
                v,
                pins,
                offsets: [wa, wb],
                beam,
            },
            loc.span,
            seen,
        );
    }

    fn conm2(&mut self, e: &Located<deck::Conm2>, seen: &mut HashMap<ElemId, Span>) {
        let Some(n) = self.node(e.g, "CONM2", e.eid.0, e.field_span(3), 3, "G") else {
            return;
        };
        let x = self.model.node(n).x;
        let (offset, frame) = if e.offset_is_basic_position {
            let o = Vector3::from(e.x) - x;
            ([o.x, o.y, o.z], Matrix3::identity())
        } else {
            let owner = format!("CONM2 {}", e.eid);
            match self.coord(e.cid, "CONM2", &owner, e.field_span(4), "4 (CID)") {
                Some(cs) => (e.x, cs.frame_at(&x)),
                None => return,
            }
        };
        let kind = ElementKind::Mass {
            node: n,
            mass: e.m,
            offset,
            inertia: e.inertia,
            frame,
        };
        self.add_element(e.eid, "CONM2", kind, e.span, seen);
    }

    fn spring_dofs<T>(
        &mut self,
        card: &str,
        id: u32,
        loc: &Located<T>,
        a: Option<(GridId, u8)>,
        b: Option<(GridId, u8)>,
    ) -> Option<[Option<(NodeIdx, u8)>; 2]> {
        let mut out = [None, None];
        let mut ok = true;
        for (k, end) in [a, b].into_iter().enumerate() {
            let Some((g, c)) = end else { continue };
            let field = 4 + 2 * k;
            match self.node(
                g,
                card,
                id,
                loc.field_span(field),
                field,
                if k == 0 { "G1" } else { "G2" },
            ) {
                Some(n) if (1..=6).contains(&c) => out[k] = Some((n, c - 1)),
                Some(_) => {
                    let d = err(
                        "E2008",
                        card,
                        loc.field_span(field + 1),
                        format!("{card} {id}: component {c} must be 1-6 for a GRID"),
                    );
                    self.push(d);
                    ok = false;
                }
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        if out[0].is_none() && out[1].is_none() {
            let d = err(
                "E2008",
                card,
                loc.field_span(4),
                format!("{card} {id}: both ends are grounded"),
            );
            self.push(d);
            return None;
        }
        if out[0].is_some() && out[0] == out[1] {
            let d = err(
                "E2008",
                card,
                loc.field_span(6),
                format!("{card} {id}: both ends are the same DOF"),
            );
            self.push(d);
            return None;
        }
        Some(out)
    }

    fn genel(&mut self, e: &Located<deck::Genel>, seen: &mut HashMap<ElemId, Span>) {
        let id = e.eid.0;
        let resolve =
            |cx: &mut Self, list: &[(GridId, u8)], what: &str| -> Option<Vec<(NodeIdx, u8)>> {
                let mut out = Vec::new();
                let mut ok = true;
                for &(g, c) in list {
                    match cx.model.node_of.get(&g) {
                        Some(&n) if (1..=6).contains(&c) => out.push((n, c - 1)),
                        Some(_) => {
                            let d = err(
                                "E2008",
                                "GENEL",
                                e.span,
                                format!("GENEL {id}: {what} component {c} of GRID {g} must be 1-6"),
                            );
                            cx.push(d);
                            ok = false;
                        }
                        None => {
                            let d = err(
                                "E2004",
                                "GENEL",
                                e.span,
                                format!(
                                "GRID {g}, required by GENEL {id} ({what} list), is not defined"
                            ),
                            );
                            cx.push(d);
                            ok = false;
                        }
                    }
                }
                ok.then_some(out)
            };
        let ui = resolve(self, &e.ui, "UI");
        let ud = resolve(self, &e.ud, "UD");
        let (Some(ui), Some(ud)) = (ui, ud) else {
            return;
        };
        let all: BTreeSet<(NodeIdx, u8)> = ui.iter().chain(&ud).copied().collect();
        if all.len() != ui.len() + ud.len() {
            let d = err(
                "E2008",
                "GENEL",
                e.span,
                format!("GENEL {id}: a DOF appears more than once in UI/UD"),
            );
            self.push(d);
            return;
        }
        let m = ui.len();
        let (flex, vals) = match &e.matrix {
            deck::GenelMatrix::Stiffness(v) => (false, v),
            deck::GenelMatrix::Flexibility(v) => (true, v),
        };
        let kz = match crate::elements::genel::symmetric_from_lower_columns(m, vals) {
            Ok(k) => k,
            Err(er) => {
                let d = err("E2008", "GENEL", e.span, format!("GENEL {id}: {er}"));
                self.push(d);
                return;
            }
        };
        let s = match &e.s {
            Some(sv) => match crate::elements::genel::s_from_rows(m, ud.len(), sv) {
                Ok(s) => Some(s),
                Err(er) => {
                    let d = err("E2008", "GENEL", e.span, format!("GENEL {id}: {er}"));
                    self.push(d);
                    return;
                }
            },
            None if !ud.is_empty() => {
                let dof = |cx: &Self, (n, c): (NodeIdx, u8)| {
                    let node = cx.model.node(n);
                    let f = node.frame.unwrap_or_else(Matrix3::identity);
                    crate::elements::genel::GenelDof {
                        pos: [node.x.x, node.x.y, node.x.z],
                        frame: [
                            [f[(0, 0)], f[(0, 1)], f[(0, 2)]],
                            [f[(1, 0)], f[(1, 1)], f[(1, 2)]],
                            [f[(2, 0)], f[(2, 1)], f[(2, 2)]],
                        ],
                        comp: c + 1,
                    }
                };
                let di: Vec<_> = ui.iter().map(|d| dof(self, *d)).collect();
                let dd: Vec<_> = ud.iter().map(|d| dof(self, *d)).collect();
                match crate::elements::genel::rigid_s(&di, &dd) {
                    Ok(s) => Some(s),
                    Err(er) => {
                        let d = err("E2008", "GENEL", e.span, format!("GENEL {id}: {er}"));
                        self.push(d);
                        return;
                    }
                }
            }
            None => None,
        };
        self.add_element(
            e.eid,
            "GENEL",
            ElementKind::Genel {
                ui,
                ud,
                flexibility: flex,
                kz,
                s,
            },
            e.span,
            seen,
        );
    }

    #[allow(clippy::too_many_arguments)]
    fn shell<T>(
        &mut self,
        e: &Located<T>,
        eid: ElemId,
        pid: PropId,
        card: &'static str,
        grids: &[GridId],
        theta: &deck::ThetaMcid,
        zoffs: f64,
        tflag: i64,
        t: &[Option<f64>],
        seen: &mut HashMap<ElemId, Span>,
    ) {
        let gname = |k: usize| format!("G{}", k + 1);
        let nodes = self.nodes_of(grids, 4, &gname, card, eid.0, &|n| e.field_span(n));
        let prop = self.prop(pid, card, eid.0, e.field_span(3), "PSHELL");
        let (Some(nodes), Some(Prop::Shell(p))) = (nodes, prop) else {
            return;
        };
        let get = |cx: &mut Self, m: Option<MatId>| m.and_then(|m| cx.material(m));
        let membrane = get(self, p.mid1);
        let bending = get(self, p.mid2);
        let shear = get(self, p.mid3);
        let Some(tt) = p.t else {
            let d = err(
                "E2005",
                "PSHELL",
                e.field_span(3),
                format!("PSHELL {}: thickness T is required", p.pid),
            );
            self.push(d);
            return;
        };
        if tflag != 0 {
            let d = err(
                "E2008",
                card,
                e.span,
                format!(
                    "{card} {eid}: TFLAG = {tflag} (relative corner thicknesses) is not supported"
                ),
            );
            self.push(d);
            return;
        }
        let corner_t = if t.iter().any(Option::is_some) {
            Some(t.iter().map(|v| v.unwrap_or(tt)).collect())
        } else {
            None
        };
        let section = ShellSection {
            membrane,
            t: tt,
            bending,
            bending_ratio: p.bending_ratio,
            shear,
            shear_ratio: p.ts_t,
            nsm: p.nsm,
            z1: p.z1.unwrap_or(-tt / 2.0),
            z2: p.z2.unwrap_or(tt / 2.0),
        };
        let (theta_deg, mcid_axis) = match theta {
            deck::ThetaMcid::Theta(a) => (*a, None),
            deck::ThetaMcid::Mcid(c) => {
                let owner = format!("{card} {eid}");
                match self.coord(*c, card, &owner, e.field_span(8), "MCID") {
                    Some(cs) => (0.0, Some(cs.axes.column(0).into_owned())),
                    None => return,
                }
            }
        };
        self.add_element(
            eid,
            card,
            ElementKind::Shell {
                nodes,
                section,
                theta_deg,
                mcid_axis,
                zoffs,
                corner_t,
            },
            e.span,
            seen,
        );
    }

    fn gap(&mut self, e: &Located<deck::Cgap>, seen: &mut HashMap<ElemId, Span>) {
        let id = e.eid.0;
        let na = self.node(e.ga, "CGAP", id, e.field_span(4), 4, "GA");
        let nb = self.node(e.gb, "CGAP", id, e.field_span(5), 5, "GB");
        let prop = self.prop(e.pid, "CGAP", id, e.field_span(3), "PGAP");
        let (Some(na), Some(nb), Some(Prop::Gap(p))) = (na, nb, prop) else {
            return;
        };
        let xa = self.model.node(na).x;
        let x_axis = match &e.orientation {
            deck::GapOrientation::Coord(c) => self
                .model
                .coords
                .get(c)
                .map(|cs| cs.axes.column(0).into_owned()),
            _ => None,
        };
        let v = match &e.orientation {
            deck::GapOrientation::Vector(v) => match self.model.node(na).frame {
                Some(t) => t * Vector3::from(*v),
                None => Vector3::from(*v),
            },
            deck::GapOrientation::Grid(g0) => {
                match self.node(*g0, "CGAP", id, e.field_span(6), 6, "G0") {
                    Some(n0) => self.model.node(n0).x - xa,
                    None => return,
                }
            }
            deck::GapOrientation::Coord(c) => {
                let owner = format!("CGAP {id}");
                match self.coord(*c, "CGAP", &owner, e.field_span(9), "9 (CID)") {
                    // With CID the gap x axis is the system's x axis and y is its y axis.
                    Some(cs) => cs.axes.column(1).into_owned(),
                    None => return,
                }
            }
        };
        let prop = GapProperty {
            u0: p.u0,
            f0: p.f0,
            ka: p.ka,
            kb: p.kb,
            kt: p.kt,
            mu1: p.mu1,
            mu2: p.mu2.unwrap_or(p.mu1),
        };
        self.add_element(
            e.eid,
            "CGAP",
            ElementKind::Gap {
                nodes: [na, nb],
                prop,
                v,
                x_axis,
            },
            e.span,
            seen,
        );
    }

    fn spcs(&mut self) {
        let b = &self.deck.bulk;
        let mut raw: BTreeMap<SetId, Vec<SpcEntry>> = BTreeMap::new();
        for s in &b.spcs {
            let Some(n) = self.node(s.grid, "SPC", s.sid.0, s.field_span(3), 3, "G") else {
                continue;
            };
            let v = raw.entry(s.sid).or_default();
            for c in s.components.iter() {
                v.push(SpcEntry {
                    node: n,
                    comp: c - 1,
                    value: s.value,
                });
            }
        }
        for s in &b.spc1s {
            let v: Vec<SpcEntry> = {
                let mut v = Vec::new();
                for &g in &s.grids.ids {
                    if let Some(n) = self.node(GridId(g), "SPC1", s.sid.0, s.field_span(4), 4, "G1")
                    {
                        for c in s.components.iter() {
                            v.push(SpcEntry {
                                node: n,
                                comp: c - 1,
                                value: 0.0,
                            });
                        }
                    }
                }
                for &(a, bb) in &s.grids.ranges {
                    // THRU ranges need not be fully populated (QRG).
                    for (i, node) in self.model.nodes.iter().enumerate() {
                        if (a..=bb).contains(&node.id.0) {
                            for c in s.components.iter() {
                                v.push(SpcEntry {
                                    node: NodeIdx(i as u32),
                                    comp: c - 1,
                                    value: 0.0,
                                });
                            }
                        }
                    }
                }
                v
            };
            raw.entry(s.sid).or_default().extend(v);
        }
        let mut adds: HashMap<SetId, &Located<deck::Spcadd>> = HashMap::new();
        for a in &b.spcadds {
            if raw.contains_key(&a.sid) || adds.contains_key(&a.sid) {
                let d = err(
                    "E2001",
                    "SPCADD",
                    a.field_span(2),
                    format!(
                        "SPCADD {} reuses a set id already defined by SPC/SPC1/SPCADD",
                        a.sid
                    ),
                );
                self.push(d);
                continue;
            }
            adds.insert(a.sid, a);
        }
        for (sid, a) in &adds {
            let mut v = Vec::new();
            for (k, s) in a.sets.iter().enumerate() {
                match raw.get(s) {
                    Some(entries) => v.extend(entries.iter().copied()),
                    None => {
                        let d = err("E2007", "SPCADD", a.field_span(3 + k), format!("SPCADD {sid} field {}: SPC set {s} is not defined (SPCADD may only combine SPC/SPC1 sets)", 3 + k));
                        self.push(d);
                    }
                }
            }
            self.model.spc_sets.insert(*sid, v);
        }
        for (sid, v) in raw {
            self.model.spc_sets.insert(sid, v);
        }
    }

    fn loads(&mut self) {
        let b = &self.deck.bulk;
        let mut sets: BTreeMap<SetId, LoadSet> = BTreeMap::new();
        for f in b.forces.iter().chain(&b.moments) {
            let card = if f.moment { "MOMENT" } else { "FORCE" };
            let Some(n) = self.node(f.grid, card, f.sid.0, f.field_span(3), 3, "G") else {
                continue;
            };
            let x = self.model.node(n).x;
            let owner = format!("{card} {}", f.sid);
            let Some(cs) = self.coord(f.cid, card, &owner, f.field_span(4), "4 (CID)") else {
                continue;
            };
            let v = cs.frame_at(&x) * (f.scale * Vector3::from(f.n));
            let mut fm = [0.0; 6];
            let o = if f.moment { 3 } else { 0 };
            fm[o] = v.x;
            fm[o + 1] = v.y;
            fm[o + 2] = v.z;
            sets.entry(f.sid)
                .or_default()
                .nodal
                .push(NodalLoad { node: n, fm });
        }
        for g in &b.gravs {
            let owner = format!("GRAV {}", g.sid);
            let Some(cs) = self.coord(g.cid, "GRAV", &owner, g.field_span(3), "3 (CID)") else {
                continue;
            };
            let a = cs.axes * (g.a * Vector3::from(g.n));
            sets.entry(g.sid).or_default().gravity.push(a);
        }
        let elem_index: HashMap<ElemId, usize> = self
            .model
            .elements
            .iter()
            .enumerate()
            .map(|(i, e)| (e.id, i))
            .collect();
        for p in &b.ploads {
            let mut face = Vec::new();
            let grids: Vec<GridId> = p.grids.iter().copied().chain(p.g4).collect();
            for (k, g) in grids.iter().enumerate() {
                if let Some(n) = self.node(
                    *g,
                    "PLOAD",
                    p.sid.0,
                    p.field_span(4 + k),
                    4 + k,
                    &format!("G{}", k + 1),
                ) {
                    face.push(n);
                }
            }
            if face.len() == grids.len() {
                sets.entry(p.sid).or_default().pressures.push(PressureLoad {
                    element: None,
                    p: vec![p.p; face.len()],
                    face,
                    direction: None,
                });
            }
        }
        for p in &b.pload2s {
            let mut ids: Vec<ElemId> = p.elements.ids.iter().map(|&i| ElemId(i)).collect();
            for &(a, bb) in &p.elements.ranges {
                ids.extend(
                    self.model
                        .elements
                        .iter()
                        .filter(|e| (a..=bb).contains(&e.id.0))
                        .map(|e| e.id),
                );
            }
            for id in ids {
                match elem_index.get(&id) {
                    Some(&i)
                        if matches!(self.model.elements[i].kind, ElementKind::Shell { .. }) =>
                    {
                        let nn = shell_corners(&self.model.elements[i]);
                        sets.entry(p.sid).or_default().pressures.push(PressureLoad {
                            element: Some(i),
                            p: vec![p.p; nn],
                            face: Vec::new(),
                            direction: None,
                        });
                    }
                    Some(_) => {
                        let d = err("E2008", "PLOAD2", p.field_span(4), format!("PLOAD2 {}: element {id} is not a shell (CTRIA3/CQUAD4/CTRIA6/CQUAD8)", p.sid));
                        self.push(d);
                    }
                    None => {
                        let d = err(
                            "E2008",
                            "PLOAD2",
                            p.field_span(4),
                            format!("PLOAD2 {}: element {id} is not defined", p.sid),
                        );
                        self.push(d);
                    }
                }
            }
        }
        for p in &b.pload4s {
            let last = p.thru.unwrap_or(p.eid);
            let targets: Vec<usize> = if p.thru.is_some() {
                self.model
                    .elements
                    .iter()
                    .enumerate()
                    .filter(|(_, e)| (p.eid.0..=last.0).contains(&e.id.0))
                    .map(|(i, _)| i)
                    .collect()
            } else {
                match elem_index.get(&p.eid) {
                    Some(&i) => vec![i],
                    None => {
                        let d = err(
                            "E2008",
                            "PLOAD4",
                            p.field_span(3),
                            format!("PLOAD4 {}: element {} is not defined", p.sid, p.eid),
                        );
                        self.push(d);
                        continue;
                    }
                }
            };
            let owner = format!("PLOAD4 {}", p.sid);
            let direction = match p.n {
                Some(n) if n.iter().any(|v| *v != 0.0) => {
                    match self.coord(p.cid, "PLOAD4", &owner, p.field_span(10), "10 (CID)") {
                        Some(cs) => Some(cs.axes * Vector3::from(n)),
                        None => continue,
                    }
                }
                _ => None,
            };
            let p1 = p.p[0];
            for i in targets {
                let el = &self.model.elements[i];
                let pv: Vec<f64> =
                    p.p.iter()
                        .map(|v| if v.is_nan() { p1 } else { *v })
                        .collect();
                match &el.kind {
                    ElementKind::Shell { .. } => {
                        let nn = shell_corners(el);
                        sets.entry(p.sid).or_default().pressures.push(PressureLoad {
                            element: Some(i),
                            p: pv[..nn.min(4)].to_vec(),
                            face: Vec::new(),
                            direction,
                        });
                    }
                    ElementKind::Solid { nodes, .. } => {
                        let mut face = Vec::new();
                        for g in [p.g1, p.g34].into_iter().flatten() {
                            match self.model.node_of.get(&g) {
                                Some(n) if nodes.contains(n) => face.push(*n),
                                _ => {
                                    let d = err(
                                        "E2008",
                                        "PLOAD4",
                                        p.field_span(8),
                                        format!(
                                            "PLOAD4 {}: GRID {g} is not a node of {} {}",
                                            p.sid, el.card, el.id
                                        ),
                                    );
                                    self.diags.push(d);
                                }
                            }
                        }
                        sets.entry(p.sid).or_default().pressures.push(PressureLoad {
                            element: Some(i),
                            p: pv,
                            face,
                            direction,
                        });
                    }
                    _ => {
                        let d = err(
                            "E2008",
                            "PLOAD4",
                            p.field_span(3),
                            format!(
                                "PLOAD4 {}: element {} {} cannot carry a pressure",
                                p.sid, el.card, el.id
                            ),
                        );
                        self.diags.push(d);
                    }
                }
            }
        }
        // LOAD combinations: LOAD = S * sum(Si * set_i); they combine FORCE/MOMENT/GRAV/PLOAD
        // sets, not other LOAD cards (QRG).
        let mut combos: Vec<(SetId, LoadSet)> = Vec::new();
        for l in &b.loads {
            if sets.contains_key(&l.sid) || combos.iter().any(|(s, _)| *s == l.sid) {
                let d = err("E2001", "LOAD", l.field_span(2), format!("LOAD {} reuses a load set id that FORCE/MOMENT/GRAV/PLOAD or another LOAD already define", l.sid));
                self.push(d);
                continue;
            }
            let mut total = LoadSet::default();
            for (k, (si, set)) in l.terms.iter().enumerate() {
                let f = 4 + 2 * k;
                match sets.get(set) {
                    Some(src) => {
                        let s = l.scale * si;
                        total.nodal.extend(src.nodal.iter().map(|n| NodalLoad {
                            node: n.node,
                            fm: n.fm.map(|v| v * s),
                        }));
                        total.gravity.extend(src.gravity.iter().map(|g| g * s));
                        total
                            .pressures
                            .extend(src.pressures.iter().map(|p| PressureLoad {
                                p: p.p.iter().map(|v| v * s).collect(),
                                ..p.clone()
                            }));
                    }
                    None => {
                        let d = err("E2007", "LOAD", l.field_span(f + 1), format!("LOAD {} field {} (L{}): load set {set} is not defined (LOAD combines FORCE, MOMENT, GRAV and PLOAD sets)", l.sid, f + 1, k + 1));
                        self.push(d);
                    }
                }
            }
            combos.push((l.sid, total));
        }
        sets.extend(combos);
        self.model.load_sets = sets;
    }

    fn methods(&mut self) {
        for e in &self.deck.bulk.eigrls {
            if self.model.eigen.contains_key(&e.sid) {
                let d = err(
                    "E2001",
                    "EIGRL",
                    e.field_span(2),
                    format!("duplicate EIGRL set id {}", e.sid),
                );
                self.push(d);
                continue;
            }
            self.model.eigen.insert(
                e.sid,
                EigenRequest {
                    sid: e.sid,
                    v1: e.v1,
                    v2: e.v2,
                    nd: e.nd.map(|n| n.max(0) as usize),
                    msglvl: e.msglvl as i32,
                    norm_mass: matches!(e.norm, deck::EigNorm::Mass),
                },
            );
        }
        for n in &self.deck.bulk.nlparms {
            // fields NASTRAN uses for its Newton / quasi-Newton strategy: gearfe's gap solver
            // has one strategy (see solvers::nonlinear), so they are read and warned about
            let unused: Vec<(usize, &str)> = [
                (5, "KMETHOD", n.kmethod.is_some()),
                (6, "KSTEP", n.kstep.is_some()),
                (13, "MAXDIV", n.maxdiv.is_some()),
                (14, "MAXQN", n.maxqn.is_some()),
                (15, "MAXLS", n.maxls.is_some()),
                (16, "FSTRESS", n.fstress.is_some()),
                (17, "LSTOL", n.lstol.is_some()),
            ]
            .into_iter()
            .filter(|f| f.2)
            .map(|f| (f.0, f.1))
            .collect();
            if let Some(&(first, _)) = unused.first() {
                let names: Vec<&str> = unused.iter().map(|f| f.1).collect();
                self.push(
                    Diagnostic::warning(
                        "W2003",
                        format!(
                            "NLPARM {}: {} read but without effect: the gap solver refactors the \
                             tangent whenever a gap changes state (Newton on the gap states, \
                             exact once they settle), bisects a failing increment up to 5 \
                             times, and has no quasi-Newton updates, line searches or \
                             divergence counter",
                            n.id,
                            names.join(", ")
                        ),
                    )
                    .with_span(n.field_span(first))
                    .with_card("NLPARM"),
                );
            }
            if self.model.nonlinear.contains_key(&n.id) {
                let d = err(
                    "E2001",
                    "NLPARM",
                    n.field_span(2),
                    format!("duplicate NLPARM id {}", n.id),
                );
                self.push(d);
                continue;
            }
            self.model.nonlinear.insert(
                n.id,
                NonlinearParams {
                    id: n.id,
                    ninc: n.ninc.unwrap_or(10).max(1) as usize,
                    max_iter: n.maxiter.unwrap_or(25).max(1) as usize,
                    eps_u: n.epsu.unwrap_or(1e-2),
                    eps_p: n.epsp.unwrap_or(1e-2),
                    eps_w: n.epsw.unwrap_or(1e-2),
                    conv_u: n.conv.as_deref().is_some_and(|c| c.contains('U')),
                    conv_p: n.conv.as_deref().is_none_or(|c| c.contains('P')),
                    conv_w: n.conv.as_deref().is_none_or(|c| c.contains('W')),
                    intout: n.intout.as_deref().is_some_and(|c| c != "NO"),
                },
            );
        }
    }

    fn selection(
        &mut self,
        sc: &deck::Subcase,
        req: &Option<deck::OutputRequest>,
        what: &str,
    ) -> Selection {
        let Some(r) = req else { return Selection::None };
        match r.selection {
            deck::OutputSelection::All => Selection::All,
            deck::OutputSelection::None => Selection::None,
            deck::OutputSelection::Set(n) => {
                match sc.set(n) {
                    Some(set) if set.all => Selection::All,
                    Some(set) => {
                        let mut ids = Vec::new();
                        for it in &set.items {
                            match *it {
                                deck::SetItem::One(a) => ids.push(a),
                                deck::SetItem::Range(a, b) => {
                                    ids.extend(a..=b.min(a.saturating_add(10_000_000)))
                                }
                            }
                        }
                        ids.sort_unstable();
                        ids.dedup();
                        Selection::Ids(ids)
                    }
                    None => {
                        self.push(Diagnostic::error("E2009", format!("{what} = {n}: case-control SET {n} is not defined in subcase {}", sc.id)).with_span(r.span));
                        Selection::None
                    }
                }
            }
        }
    }

    fn subcases(&mut self) {
        let deck = self.deck;
        let list: Vec<deck::Subcase> = if deck.case.subcases.is_empty() {
            let mut d = deck.case.defaults.clone();
            d.id = 1;
            vec![d]
        } else {
            deck.case.subcases.clone()
        };
        let sol = self.model.sol.unwrap_or(Sol::Statics);
        for sc in &list {
            let check = |cx: &mut Self,
                         r: &Option<deck::SetRef>,
                         exists: bool,
                         what: &str,
                         cards: &str|
             -> Option<SetId> {
                let r = r.as_ref()?;
                if !exists {
                    cx.push(
                        Diagnostic::error(
                            "E2009",
                            format!(
                                "{what} = {} in subcase {}: no {cards} set {} in the bulk data",
                                r.id, sc.id, r.id
                            ),
                        )
                        .with_span(r.span),
                    );
                    return None;
                }
                Some(r.id)
            };
            let load_ok = sc
                .load
                .as_ref()
                .is_some_and(|r| self.model.load_sets.contains_key(&r.id));
            let spc_ok = sc
                .spc
                .as_ref()
                .is_some_and(|r| self.model.spc_sets.contains_key(&r.id));
            let method_ok = sc
                .method
                .as_ref()
                .is_some_and(|r| self.model.eigen.contains_key(&r.id));
            let nl_ok = sc
                .nlparm
                .as_ref()
                .is_some_and(|r| self.model.nonlinear.contains_key(&r.id));
            let load = check(
                self,
                &sc.load,
                load_ok,
                "LOAD",
                "FORCE/MOMENT/GRAV/PLOAD/LOAD",
            );
            let spc = check(self, &sc.spc, spc_ok, "SPC", "SPC/SPC1/SPCADD");
            let method = check(self, &sc.method, method_ok, "METHOD", "EIGRL");
            let nlparm = check(self, &sc.nlparm, nl_ok, "NLPARM", "NLPARM");
            if sol == Sol::Modes && method.is_none() && sc.method.is_none() {
                self.push(
                    Diagnostic::error(
                        "E2009",
                        format!(
                            "SOL 103 subcase {} has no METHOD = n selecting an EIGRL",
                            sc.id
                        ),
                    )
                    .with_span_opt(sc.span.or(deck.exec.sol_span)),
                );
            }
            if sol == Sol::Nonlinear && nlparm.is_none() && sc.nlparm.is_none() {
                self.push(
                    Diagnostic::error(
                        "E2009",
                        format!(
                            "SOL 106 subcase {} has no NLPARM = n selecting the load increments",
                            sc.id
                        ),
                    )
                    .with_span_opt(sc.span.or(deck.exec.sol_span))
                    .with_help(
                        "add NLPARM = 1 to the subcase and e.g. `NLPARM,1,10` to the bulk data",
                    ),
                );
            }
            let output = OutputRequests {
                displacement: self.selection(sc, &sc.displacement, "DISPLACEMENT"),
                spc_forces: self.selection(sc, &sc.spcforces, "SPCFORCES"),
                element_forces: self.selection(sc, &sc.force, "FORCE"),
                stresses: self.selection(sc, &sc.stress, "STRESS"),
            };
            self.model.subcases.push(Subcase {
                id: sc.id,
                label: sc
                    .label
                    .clone()
                    .or_else(|| sc.subtitle.clone())
                    .unwrap_or_default(),
                load,
                spc,
                method,
                nlparm,
                output,
            });
        }
    }
}

/// CBAR and CBEAM share these fields.
struct BarCard {
    eid: ElemId,
    pid: PropId,
    ga: GridId,
    gb: GridId,
    orientation: deck::Orientation,
    offt: String,
    pa: Option<deck::Components>,
    pb: Option<deck::Components>,
    wa: [f64; 3],
    wb: [f64; 3],
}

impl From<deck::Cbar> for BarCard {
    fn from(c: deck::Cbar) -> Self {
        BarCard {
            eid: c.eid,
            pid: c.pid,
            ga: c.ga,
            gb: c.gb,
            orientation: c.orientation,
            offt: c.offt,
            pa: c.pa,
            pb: c.pb,
            wa: c.wa,
            wb: c.wb,
        }
    }
}

impl From<deck::Cbeam> for BarCard {
    fn from(c: deck::Cbeam) -> Self {
        BarCard {
            eid: c.eid,
            pid: c.pid,
            ga: c.ga,
            gb: c.gb,
            orientation: c.orientation,
            offt: c.offt,
            pa: c.pa,
            pb: c.pb,
            wa: c.wa,
            wb: c.wb,
        }
    }
}

fn plane_card_name(c: deck::PlaneCard) -> &'static str {
    match c {
        deck::PlaneCard::Cplstn3 => "CPLSTN3",
        deck::PlaneCard::Cplstn4 => "CPLSTN4",
        deck::PlaneCard::Cplstn6 => "CPLSTN6",
        deck::PlaneCard::Cplstn8 => "CPLSTN8",
        deck::PlaneCard::Cplsts3 => "CPLSTS3",
        deck::PlaneCard::Cplsts4 => "CPLSTS4",
        deck::PlaneCard::Cplsts6 => "CPLSTS6",
        deck::PlaneCard::Cplsts8 => "CPLSTS8",
    }
}

fn shell_corners(e: &Element) -> usize {
    match &e.kind {
        ElementKind::Shell { nodes, .. } => match nodes.len() {
            3 | 6 => 3,
            _ => 4,
        },
        _ => 0,
    }
}
