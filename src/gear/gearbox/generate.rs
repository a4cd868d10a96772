//! Deck generator: the parametric casing (six plates, two bearing plates with bosses, bores and
//! a stitch-welded reinforcing patch each), shafts, gears, mesh, bearings and mounts as one
//! NASTRAN bulk-data deck (SI units: m, kg, s, N, Pa).
//!
//! Layout (basic system): x along the shafts (bearing plates at x = 0 and x = L), y across the
//! shafts (pinion at y = W/2 - c/2, gear at y = W/2 + c/2), z up (base plate at z = 0 on four
//! rubber pads). Grid and element ids are grouped by part so results can be split by part
//! ([`Part`]).
//!
//! Welds (thesis fig. 4.4): each patch grid is a coincident duplicate of the base-plate grid
//! below it, except on a weld, where the patch element uses the base-plate grid itself. The
//! patch is welded all round each boss (bearing housing) and, along its outer edge, as the
//! `patch.weld` pattern says.

use super::config::GearboxConfig;
use crate::deck::write::{FieldSize, Value, Writer};
use std::collections::{BTreeMap, HashMap};

/// Which part of the gearbox an element belongs to (for strain-energy classification).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// Bearing plate x = 0.
    FrontPlate,
    /// Bearing plate x = L.
    BackPlate,
    /// Side plate y = 0.
    SidePlateY0,
    /// Side plate y = W.
    SidePlateY1,
    BasePlate,
    TopPlate,
    /// Bosses around the bores (bearing housings).
    Boss,
    /// Reinforcing patches.
    Patch,
    Shaft,
    /// Gear masses (no stiffness).
    GearMass,
    Bearing,
    Mesh,
    Mount,
    Coupling,
    /// Stiff massless arms of the CELAS variant.
    Arm,
}

impl Part {
    pub fn is_casing(self) -> bool {
        matches!(
            self,
            Part::FrontPlate
                | Part::BackPlate
                | Part::SidePlateY0
                | Part::SidePlateY1
                | Part::BasePlate
                | Part::TopPlate
                | Part::Boss
                | Part::Patch
        )
    }
    pub fn name(self) -> &'static str {
        match self {
            Part::FrontPlate => "front_plate",
            Part::BackPlate => "back_plate",
            Part::SidePlateY0 => "side_plate_y0",
            Part::SidePlateY1 => "side_plate_y1",
            Part::BasePlate => "base_plate",
            Part::TopPlate => "top_plate",
            Part::Boss => "boss",
            Part::Patch => "patch",
            Part::Shaft => "shaft",
            Part::GearMass => "gear_mass",
            Part::Bearing => "bearing",
            Part::Mesh => "mesh",
            Part::Mount => "mount",
            Part::Coupling => "coupling",
            Part::Arm => "arm",
        }
    }
}

/// Variants of the generated deck.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct DeckOptions {
    /// GENEL -> CELAS (+ stiff arms for the mesh) and CQUAD8 -> CQUAD4: the peer deck.
    pub genel_as_celas: bool,
    /// Leave out shafts, gears, mesh and couplings (bearing-support stiffness model: casing,
    /// bearings and mounts only; the bearing grids keep their translations).
    pub casing_only: bool,
    /// Mount pads fixed (no rubber): the casing's own support stiffness.
    pub rigid_mounts: bool,
}

/// A generated deck with the ids the analyses need.
#[derive(Clone, Debug)]
pub struct GearboxDeck {
    pub text: String,
    /// Element id -> part.
    pub parts: BTreeMap<u32, Part>,
    /// Bearing grids (shaft side, at the bore centres): pinion x=0, pinion x=L, gear x=0,
    /// gear x=L.
    pub bearing_grids: [u32; 4],
    /// Pinion and gear grids (CONM2).
    pub gear_grids: [u32; 2],
    /// Line-of-action unit vector n in basic (mesh deflection = n.(u_p - u_g) + r1 th_p +
    /// r2 th_g).
    pub mesh_direction: [f64; 3],
    pub n_grids: usize,
    pub n_elements: usize,
    /// Element counts by card name.
    pub cards: BTreeMap<&'static str, usize>,
    /// Grids of the base layer of the casing (for plots): id -> position.
    pub casing_grids: usize,
    /// Patch grids that are coincident duplicates (not welded).
    pub duplicate_grids: usize,
    /// Patch edge grids welded to the base plate.
    pub welded_edge_grids: usize,
}

const PID_WALL: [u32; 6] = [1, 2, 3, 4, 5, 6];
const PID_BOSS: u32 = 7;
const PID_PATCH: u32 = 8;
const PID_SHAFT: u32 = 20;
const PID_ARM: u32 = 21;
const PID_SPOKE: u32 = 22;
const MID_STEEL: u32 = 1;
const MID_RIGID: u32 = 2;
const CID_MESH: u32 = 10;

/// Points of an interval list: `breaks` with each interval divided into `counts[k]` parts.
fn lines(breaks: &[f64], counts: &[usize]) -> Vec<f64> {
    let mut v = vec![breaks[0]];
    for (k, w) in breaks.windows(2).enumerate() {
        let n = counts[k];
        for i in 1..=n {
            v.push(if i == n {
                w[1]
            } else {
                w[0] + (w[1] - w[0]) * i as f64 / n as f64
            });
        }
    }
    v
}

fn count(len: f64, h: f64, even: bool, min: usize) -> usize {
    let mut n = ((len / h).round() as usize).max(min);
    if even && n % 2 == 1 {
        n += 1;
    }
    n
}

/// Grid table keyed by position (and layer), ids in creation order.
struct Grids {
    map: HashMap<(i64, i64, i64, u8), u32>,
    list: Vec<(u32, [f64; 3], u32, String)>,
}

impl Grids {
    fn key(x: [f64; 3], layer: u8) -> (i64, i64, i64, u8) {
        let q = |v: f64| (v * 1e7).round() as i64;
        (q(x[0]), q(x[1]), q(x[2]), layer)
    }
    /// The grid at `x` on `layer`, created with id `next()` if new.
    fn at(&mut self, x: [f64; 3], layer: u8, next: &mut u32) -> u32 {
        let k = Self::key(x, layer);
        if let Some(&id) = self.map.get(&k) {
            return id;
        }
        let id = *next;
        *next += 1;
        self.map.insert(k, id);
        self.list.push((id, x, 0, String::new()));
        id
    }
    /// A new grid (never shared) with CD and PS.
    fn add(&mut self, id: u32, x: [f64; 3], cd: u32, ps: &str) -> u32 {
        self.list.push((id, x, cd, ps.to_string()));
        id
    }
}

struct Out {
    w: Writer,
    parts: BTreeMap<u32, Part>,
    cards: BTreeMap<&'static str, usize>,
}

impl Out {
    fn el(&mut self, card: &'static str, eid: u32, part: Part, v: Vec<Value>) {
        self.w.fields(card, &v);
        self.parts.insert(eid, part);
        *self.cards.entry(card).or_default() += 1;
    }
}

fn iv(v: u32) -> Value {
    Value::Int(v as i64)
}
fn rv(v: f64) -> Value {
    Value::Real(v)
}

/// Generate the deck of `cfg` with `opt`.
pub fn generate(cfg: &GearboxConfig, opt: DeckOptions) -> GearboxDeck {
    let c = &cfg.casing;
    let p = &cfg.patch;
    let s = &cfg.shafts;
    let g = &cfg.gears;
    let h = c.element_size_m;
    let (lx, ly, lz) = (c.length_x_m, c.width_y_m, c.height_z_m);
    let yc = [
        ly / 2.0 - s.center_distance_m / 2.0,
        ly / 2.0 + s.center_distance_m / 2.0,
    ];
    let zs = s.axis_height_m;
    let a = p.boss_half_width_m;
    let with_patch = p.thickness_m > 0.0;
    // the patch margin interval always exists (>= one boss cell) so the lines stay the same
    let b = a + p.margin_m.max(a / 2.0);
    let cquad8_patch = p.element == "cquad8" && !opt.genel_as_celas;

    // Coordinate lines; boss squares are 4 cells a side (16 perimeter grids for the bore's
    // O-grid); patch intervals are even (CQUAD8 = 2 x 2 base cells).
    let xs = lines(&[0.0, lx], &[count(lx, h, false, 4)]);
    let gap = yc[1] - yc[0] - 2.0 * a;
    let mut yb = vec![0.0, yc[0] - b, yc[0] - a, yc[0] + a];
    let mut ycn = vec![count(yc[0] - b, h, false, 1), count(b - a, h, true, 2), 4];
    if gap > 1e-9 {
        yb.push(yc[1] - a);
        ycn.push(count(gap, h, true, 2));
    }
    yb.extend([yc[1] + a, yc[1] + b, ly]);
    ycn.extend([
        4,
        count(b - a, h, true, 2),
        count(ly - yc[1] - b, h, false, 1),
    ]);
    let ys = lines(&yb, &ycn);
    let zb = [0.0, zs - b, zs - a, zs + a, zs + b, lz];
    let zcn = [
        count(zs - b, h, false, 1),
        count(b - a, h, true, 2),
        4,
        count(b - a, h, true, 2),
        count(lz - zs - b, h, false, 1),
    ];
    let zl = lines(&zb, &zcn);
    let find = |v: &[f64], x: f64| -> usize {
        v.iter()
            .position(|t| (t - x).abs() < 1e-9)
            .unwrap_or_default()
    };
    let iy_boss = [find(&ys, yc[0] - a), find(&ys, yc[1] - a)];
    let iz_boss = find(&zl, zs - a);
    let (ip0, ip1) = (find(&ys, yc[0] - b), find(&ys, yc[1] + b));
    let (jp0, jp1) = (find(&zl, zs - b), find(&zl, zs + b));
    let in_boss = |i: usize, j: usize| -> Option<usize> {
        // cell (i, j) inside a boss square?
        (0..2).find(|&k| i >= iy_boss[k] && i < iy_boss[k] + 4 && j >= iz_boss && j < iz_boss + 4)
    };

    let mut grids = Grids {
        map: HashMap::new(),
        list: Vec::new(),
    };
    let mut next_base = 1u32;
    let mut next_dup = 200_001u32;
    let mut out = Out {
        w: Writer::new(FieldSize::Auto),
        parts: BTreeMap::new(),
        cards: BTreeMap::new(),
    };
    let mut body = Writer::new(FieldSize::Auto);
    std::mem::swap(&mut out.w, &mut body);
    let tri = c.plate_element == "ctria3";
    let mut eid_of = [
        100_001u32, 200_001, 300_001, 400_001, 500_001, 600_001, 700_001, 800_001,
    ];

    // --- walls -------------------------------------------------------------------------
    // (part, slot, fixed axis, value, the two in-plane line lists and axes)
    type Wall<'a> = (Part, usize, usize, f64, &'a [f64], usize, &'a [f64], usize);
    let walls: [Wall; 6] = [
        (Part::FrontPlate, 0, 0, 0.0, &ys, 1, &zl, 2),
        (Part::BackPlate, 1, 0, lx, &ys, 1, &zl, 2),
        (Part::SidePlateY0, 2, 1, 0.0, &xs, 0, &zl, 2),
        (Part::SidePlateY1, 3, 1, ly, &xs, 0, &zl, 2),
        (Part::BasePlate, 4, 2, 0.0, &xs, 0, &ys, 1),
        (Part::TopPlate, 5, 2, lz, &xs, 0, &ys, 1),
    ];
    let pt = |fa: usize, fv: f64, ua: usize, u: f64, va: usize, v: f64| {
        let mut x = [0.0; 3];
        x[fa] = fv;
        x[ua] = u;
        x[va] = v;
        x
    };
    // Bore rings (inner circle grids, 16 per bore): [plate][bore]
    let mut rings: [[Vec<u32>; 2]; 2] = Default::default();
    let mut welded_total = 0usize;
    for &(part, slot, fa, fv, us, ua, vs, va) in &walls {
        let bearing_plate = fa == 0;
        for j in 0..vs.len() - 1 {
            for i in 0..us.len() - 1 {
                if bearing_plate && in_boss(i, j).is_some() {
                    continue;
                }
                let n = [
                    grids.at(pt(fa, fv, ua, us[i], va, vs[j]), 0, &mut next_base),
                    grids.at(pt(fa, fv, ua, us[i + 1], va, vs[j]), 0, &mut next_base),
                    grids.at(pt(fa, fv, ua, us[i + 1], va, vs[j + 1]), 0, &mut next_base),
                    grids.at(pt(fa, fv, ua, us[i], va, vs[j + 1]), 0, &mut next_base),
                ];
                shell(&mut out, &mut eid_of, slot, PID_WALL[slot], part, n, tri);
            }
        }
        if !bearing_plate {
            continue;
        }
        // Bosses: O-grid from the 16 perimeter grids of the square to the bore circle.
        for (k, ring) in rings[slot].iter_mut().enumerate() {
            let (i0, j0) = (iy_boss[k], iz_boss);
            // perimeter counter-clockwise in (y, z), starting at angle 0 (mid of the +y side)
            let mut per: Vec<(usize, usize)> = Vec::new();
            for t in 0..2 {
                per.push((i0 + 4, j0 + 2 + t));
            }
            for t in 0..4 {
                per.push((i0 + 4 - t, j0 + 4));
            }
            for t in 0..4 {
                per.push((i0, j0 + 4 - t));
            }
            for t in 0..4 {
                per.push((i0 + t, j0));
            }
            for t in 0..2 {
                per.push((i0 + 4, j0 + t));
            }
            let outer: Vec<u32> = per
                .iter()
                .map(|&(i, j)| grids.at(pt(fa, fv, ua, us[i], va, vs[j]), 0, &mut next_base))
                .collect();
            let outer_x: Vec<[f64; 3]> = per
                .iter()
                .map(|&(i, j)| pt(fa, fv, ua, us[i], va, vs[j]))
                .collect();
            let layers = 2;
            let mut prev = outer.clone();
            for l in (0..layers).rev() {
                let sfrac = l as f64 / layers as f64;
                let cur: Vec<u32> = (0..16)
                    .map(|m| {
                        let phi = std::f64::consts::PI * 2.0 * m as f64 / 16.0;
                        let circ = pt(
                            fa,
                            fv,
                            ua,
                            yc[k] + p.bore_radius_m * phi.cos(),
                            va,
                            zs + p.bore_radius_m * phi.sin(),
                        );
                        let mut x = [0.0; 3];
                        for d in 0..3 {
                            x[d] = circ[d] + sfrac * (outer_x[m][d] - circ[d]);
                        }
                        grids.at(x, 0, &mut next_base)
                    })
                    .collect();
                for m in 0..16 {
                    let m1 = (m + 1) % 16;
                    shell(
                        &mut out,
                        &mut eid_of,
                        6,
                        PID_BOSS,
                        Part::Boss,
                        [cur[m], cur[m1], prev[m1], prev[m]],
                        tri,
                    );
                }
                prev = cur;
            }
            *ring = prev;
        }
        // Reinforcing patch over both bosses.
        if with_patch {
            let perimeter: Vec<(usize, usize)> = {
                let mut v = Vec::new();
                for i in ip0..ip1 {
                    v.push((i, jp0));
                }
                for j in jp0..jp1 {
                    v.push((ip1, j));
                }
                for i in (ip0 + 1..=ip1).rev() {
                    v.push((i, jp1));
                }
                for j in (jp0 + 1..=jp1).rev() {
                    v.push((ip0, j));
                }
                v
            };
            let corners = [(ip0, jp0), (ip1, jp0), (ip1, jp1), (ip0, jp1)];
            let welded: std::collections::HashSet<(usize, usize)> = perimeter
                .iter()
                .enumerate()
                .filter(|(sidx, ij)| match p.weld.as_str() {
                    "continuous" => true,
                    "none" => false,
                    _ => {
                        corners.contains(ij)
                            || sidx % (p.stitch_weld_nodes + p.stitch_gap_nodes)
                                < p.stitch_weld_nodes
                    }
                })
                .map(|(_, ij)| *ij)
                .collect();
            welded_total += welded.len();
            let on_boss_edge = |i: usize, j: usize| {
                (0..2).any(|k| {
                    let (i0, j0) = (iy_boss[k], iz_boss);
                    i >= i0
                        && i <= i0 + 4
                        && j >= j0
                        && j <= j0 + 4
                        && (i == i0 || i == i0 + 4 || j == j0 || j == j0 + 4)
                })
            };
            let layer = 1 + slot as u8;
            let mut node = |grids: &mut Grids, i: usize, j: usize| -> u32 {
                let x = pt(fa, fv, ua, us[i], va, vs[j]);
                if on_boss_edge(i, j) || welded.contains(&(i, j)) {
                    grids.at(x, 0, &mut next_base)
                } else {
                    grids.at(x, layer, &mut next_dup)
                }
            };
            let step = if cquad8_patch { 2 } else { 1 };
            let mut j = jp0;
            while j < jp1 {
                let mut i = ip0;
                while i < ip1 {
                    if in_boss(i, j).is_some() {
                        i += step;
                        continue;
                    }
                    if cquad8_patch {
                        let n = [
                            node(&mut grids, i, j),
                            node(&mut grids, i + 2, j),
                            node(&mut grids, i + 2, j + 2),
                            node(&mut grids, i, j + 2),
                            node(&mut grids, i + 1, j),
                            node(&mut grids, i + 2, j + 1),
                            node(&mut grids, i + 1, j + 2),
                            node(&mut grids, i, j + 1),
                        ];
                        let e = eid_of[7];
                        eid_of[7] += 1;
                        let mut v = vec![iv(e), iv(PID_PATCH)];
                        v.extend(n.iter().map(|&x| iv(x)));
                        out.el("CQUAD8", e, Part::Patch, v);
                    } else {
                        let n = [
                            node(&mut grids, i, j),
                            node(&mut grids, i + 1, j),
                            node(&mut grids, i + 1, j + 1),
                            node(&mut grids, i, j + 1),
                        ];
                        shell(&mut out, &mut eid_of, 7, PID_PATCH, Part::Patch, n, false);
                    }
                    i += step;
                }
                j += step;
            }
        }
    }
    let casing_grids = (next_base - 1) as usize;
    let duplicate_grids = (next_dup - 200_001) as usize;
    let welded_edge_grids = welded_total;

    // --- internals ---------------------------------------------------------------------
    let alpha = g.pressure_angle_deg.to_radians();
    let n_dir = [0.0, -alpha.sin(), alpha.cos()];
    let m_dir = [0.0, alpha.cos(), alpha.sin()];
    let mut next_int = 300_001u32;
    let mut next_gnd = 400_001u32;
    let mut bearing_grids = [0u32; 4];
    let mut gear_grids = [0u32; 2];
    let a_ps = if opt.casing_only { "1456" } else { "56" };
    // bearing grids: index 2*k + end (k = 0 pinion, 1 gear; end 0 at x = 0, 1 at x = L)
    for k in 0..2 {
        for end in 0..2 {
            let id = next_int;
            next_int += 1;
            grids.add(id, [if end == 0 { 0.0 } else { lx }, yc[k], zs], 0, a_ps);
            bearing_grids[2 * k + end] = id;
        }
    }
    let mut eb = 930_001u32;
    let mut espoke = 970_001u32;
    let kr = cfg.bearings.element_stiffness_n_per_m;
    let matrix6 = cfg.bearings.model == "matrix6";
    let kt6 = if matrix6 {
        crate::elements::genel::symmetric_from_lower_columns(6, &cfg.bearings.matrix6)
            .map(|k| k.view((0, 0), (3, 3)).into_owned())
            .unwrap_or_else(|_| nalgebra::DMatrix::zeros(3, 3))
    } else {
        nalgebra::DMatrix::zeros(3, 3)
    };
    for k in 0..2 {
        for end in 0..2 {
            let ga = bearing_grids[2 * k + end];
            let ring = rings[end][k].clone();
            // Bore centre grid C, tied to the ring by massless spokes pinned at the ring: it
            // carries the bearing's axial (and, for matrix6, all translational) stiffness on
            // the shaft axis, where a spring between coincident grids is invariant under
            // rigid rotation (an axial spring from the axis to an offset ring grid is not).
            let cx = [if end == 0 { 0.0 } else { lx }, yc[k], zs];
            let gc = grids.add(next_int, cx, 0, if matrix6 { "" } else { "4" });
            next_int += 1;
            for r in 0..8 {
                out.el(
                    "CBAR",
                    espoke,
                    Part::Arm,
                    vec![
                        iv(espoke),
                        iv(if matrix6 { PID_ARM } else { PID_SPOKE }),
                        iv(gc),
                        iv(ring[2 * r]),
                        rv(1.0),
                        rv(0.0),
                        rv(0.0),
                        Value::Blank,
                        Value::Blank,
                        Value::Int(456),
                    ],
                );
                espoke += 1;
            }
            if matrix6 {
                if opt.genel_as_celas {
                    for comp in 1..=3u32 {
                        let kv = kt6[((comp - 1) as usize, (comp - 1) as usize)];
                        out.el(
                            "CELAS2",
                            eb,
                            Part::Bearing,
                            vec![iv(eb), rv(kv), iv(ga), iv(comp), iv(gc), iv(comp)],
                        );
                        eb += 1;
                    }
                } else {
                    let mut vals = Vec::new();
                    for jj in 0..6 {
                        for ii in jj..6 {
                            let sign = if (ii < 3) == (jj < 3) { 1.0 } else { -1.0 };
                            vals.push(sign * kt6[(ii % 3, jj % 3)]);
                        }
                    }
                    let ui: Vec<(u32, u32)> = (1..=3)
                        .map(|c| (ga, c))
                        .chain((1..=3).map(|c| (gc, c)))
                        .collect();
                    genel(&mut out, eb, Part::Bearing, &ui, &vals);
                    eb += 1;
                }
                continue;
            }
            if end == 0 {
                // locating bearing: axial stiffness of the eight rolling elements
                out.el(
                    "CELAS2",
                    eb,
                    Part::Bearing,
                    vec![iv(eb), rv(8.0 * kr), iv(ga), iv(1), iv(gc), iv(1)],
                );
                eb += 1;
            }
            if opt.genel_as_celas {
                // Radial CELAS2 at the 0, 90, 180 and 270 degree grids (2 k each: the same
                // bearing matrix 4 k I), each along the line A-B, so invariant.
                for r in 0..4 {
                    let gb = ring[4 * r];
                    let comp = if r % 2 == 0 { 2u32 } else { 3 };
                    out.el(
                        "CELAS2",
                        eb,
                        Part::Bearing,
                        vec![iv(eb), rv(2.0 * kr), iv(ga), iv(comp), iv(gb), iv(comp)],
                    );
                    eb += 1;
                }
                continue;
            }
            for r in 0..8 {
                let gb = ring[2 * r];
                let phi = std::f64::consts::PI * 2.0 * (2 * r) as f64 / 16.0;
                let q = [phi.cos(), phi.sin(), -phi.cos(), -phi.sin()];
                let mut vals = Vec::new();
                for jj in 0..4 {
                    for ii in jj..4 {
                        vals.push(kr * q[ii] * q[jj]);
                    }
                }
                let ui = [(ga, 2), (ga, 3), (gb, 2), (gb, 3)];
                genel(&mut out, eb, Part::Bearing, &ui, &vals);
                eb += 1;
            }
        }
    }

    if !opt.casing_only {
        // Shafts: A (x=0) -- n elements -- gear grid -- n elements -- A (x=L), pin flags 56 at
        // the bearings (self-aligning: no moment into the bearing).
        let mut es = 900_001u32;
        let xg = s.gear_position * lx;
        let ne = s.elements_per_span;
        for k in 0..2 {
            let mut chain = vec![bearing_grids[2 * k]];
            for i in 1..ne {
                let id = next_int;
                next_int += 1;
                grids.add(id, [xg * i as f64 / ne as f64, yc[k], zs], 0, "");
                chain.push(id);
            }
            let gid = next_int;
            next_int += 1;
            grids.add(gid, [xg, yc[k], zs], 0, "");
            gear_grids[k] = gid;
            chain.push(gid);
            for i in 1..ne {
                let id = next_int;
                next_int += 1;
                grids.add(
                    id,
                    [xg + (lx - xg) * i as f64 / ne as f64, yc[k], zs],
                    0,
                    "",
                );
                chain.push(id);
            }
            chain.push(bearing_grids[2 * k + 1]);
            let last = chain.len() - 2;
            for (i, w) in chain.windows(2).enumerate() {
                let pa = if i == 0 { Value::Int(56) } else { Value::Blank };
                let pb = if i == last {
                    Value::Int(56)
                } else {
                    Value::Blank
                };
                out.el(
                    "CBAR",
                    es,
                    Part::Shaft,
                    vec![
                        iv(es),
                        iv(PID_SHAFT),
                        iv(w[0]),
                        iv(w[1]),
                        rv(0.0),
                        rv(0.0),
                        rv(1.0),
                        Value::Blank,
                        pa,
                        pb,
                    ],
                );
                es += 1;
            }
        }
        // Gears: CONM2 with the full inertia (thesis eq. 4.1; I21, I31, I32 as entered).
        for (k, (m, j)) in [
            (g.pinion_mass_kg, g.pinion_inertia_kg_m2),
            (g.gear_mass_kg, g.gear_inertia_kg_m2),
        ]
        .into_iter()
        .enumerate()
        {
            let e = 910_001 + k as u32;
            let d = j * g.diametral_ratio;
            let [p21, p31, p32] = g.products_kg_m2;
            out.el(
                "CONM2",
                e,
                Part::GearMass,
                vec![
                    iv(e),
                    iv(gear_grids[k]),
                    Value::Blank,
                    rv(m),
                    Value::Blank,
                    Value::Blank,
                    Value::Blank,
                    Value::Blank,
                    rv(j),
                    rv(p21),
                    rv(d),
                    rv(p31),
                    rv(p32),
                    rv(d),
                ],
            );
        }
        // Mesh: K_e = k_m q q^T (thesis eq. 4.2), q over (T2, T3, R1) of pinion and gear.
        let (r1, r2) = (g.pinion_base_radius_m, g.gear_base_radius_m);
        let km = g.mesh_stiffness_n_per_m;
        if opt.genel_as_celas {
            let pp = [xg, yc[0] + r1 * m_dir[1], zs + r1 * m_dir[2]];
            let qq = [xg, yc[1] - r2 * m_dir[1], zs - r2 * m_dir[2]];
            let gp = grids.add(next_int, pp, CID_MESH, "");
            next_int += 1;
            let gq = grids.add(next_int, qq, CID_MESH, "");
            for (e, (ga, gb)) in [
                (960_001u32, (gear_grids[0], gp)),
                (960_002, (gear_grids[1], gq)),
            ] {
                out.el(
                    "CBAR",
                    e,
                    Part::Arm,
                    vec![
                        iv(e),
                        iv(PID_ARM),
                        iv(ga),
                        iv(gb),
                        rv(1.0),
                        rv(0.0),
                        rv(0.0),
                    ],
                );
            }
            out.el(
                "CELAS2",
                920_001,
                Part::Mesh,
                vec![iv(920_001), rv(km), iv(gp), iv(1), iv(gq), iv(1)],
            );
        } else {
            let q = [n_dir[1], n_dir[2], r1, -n_dir[1], -n_dir[2], r2];
            let mut vals = Vec::new();
            for jj in 0..6 {
                for ii in jj..6 {
                    vals.push(km * q[ii] * q[jj]);
                }
            }
            let ui = [
                (gear_grids[0], 2),
                (gear_grids[0], 3),
                (gear_grids[0], 4),
                (gear_grids[1], 2),
                (gear_grids[1], 3),
                (gear_grids[1], 4),
            ];
            genel(&mut out, 920_001, Part::Mesh, &ui, &vals);
        }
        // Couplings to the flywheels (treated as fixed: far heavier than the gears).
        for (e, (ga, kt)) in [
            (950_001u32, (bearing_grids[0], s.input_coupling_n_m_per_rad)),
            (950_002, (bearing_grids[3], s.output_coupling_n_m_per_rad)),
        ] {
            if kt > 0.0 {
                let gnd = grids.add(next_gnd, grids_pos(&grids, ga), 0, "123456");
                next_gnd += 1;
                out.el(
                    "CELAS2",
                    e,
                    Part::Coupling,
                    vec![iv(e), rv(kt), iv(ga), iv(4), iv(gnd), iv(4)],
                );
            }
        }
    }

    // --- mounts ------------------------------------------------------------------------
    let mt = &cfg.mounts;
    let mut em = 940_001u32;
    let near = |v: &[f64], x: f64| -> f64 {
        v.iter()
            .copied()
            .min_by(|a, b| (a - x).abs().total_cmp(&(b - x).abs()))
            .unwrap_or(x)
    };
    for (px, py) in [
        (mt.inset_m, mt.inset_m),
        (lx - mt.inset_m, mt.inset_m),
        (mt.inset_m, ly - mt.inset_m),
        (lx - mt.inset_m, ly - mt.inset_m),
    ] {
        let x = [near(&xs, px), near(&ys, py), 0.0];
        let gpad = grids.at(x, 0, &mut next_base);
        if opt.rigid_mounts {
            if let Some(e) = grids.list.iter_mut().find(|e| e.0 == gpad) {
                e.3 = "123".into();
            }
            continue;
        }
        let gnd = grids.add(next_gnd, x, 0, "123456");
        next_gnd += 1;
        for (comp, k) in [
            (1u32, mt.shear_ratio * mt.compression_n_per_m),
            (2, mt.shear_ratio * mt.compression_n_per_m),
            (3, mt.compression_n_per_m),
        ] {
            out.el(
                "CELAS2",
                em,
                Part::Mount,
                vec![iv(em), rv(k), iv(gpad), iv(comp), iv(gnd), iv(comp)],
            );
            em += 1;
        }
    }

    // --- assemble the text -------------------------------------------------------------
    std::mem::swap(&mut out.w, &mut body);
    let mut w = Writer::new(FieldSize::Auto);
    let n_el = out.parts.len();
    w.comment(&format!(
        "gearfe gearbox deck: {} ({} grids, {} elements)\n\
         generated by `gearfe gearbox` from a gearfe-gearbox/1 file; SI units (m, kg, s, N, Pa)\n\
         x along the shafts (bearing plates x = 0, {lx}), y across (pinion y = {:.6}, gear y = {:.6}), z up\n\
         casing {lx} x {ly} x {lz} m; plates t = {} (bearing), {} (sides), {} (base), {} (top) m\n\
         patch t = {} m, weld = {}; bearings {}; mounts K_c = {} N/m, K_s = {} x K_c; k_m = {} N/m{}",
        cfg.name,
        grids.list.len(),
        n_el,
        yc[0],
        yc[1],
        c.bearing_plate_thickness_m,
        c.side_plate_thickness_m,
        c.base_plate_thickness_m,
        c.top_plate_thickness_m,
        p.thickness_m,
        p.weld,
        cfg.bearings.model,
        mt.compression_n_per_m,
        mt.shear_ratio,
        g.mesh_stiffness_n_per_m,
        if opt.genel_as_celas {
            "\nGENEL replaced by CELAS2 (bearings: y/z pairs; mesh: CELAS2 on stiff massless arms), CQUAD8 by CQUAD4"
        } else {
            ""
        }
    ));
    w.line("SOL 103");
    w.line("CEND");
    w.line(&format!("TITLE = {}", cfg.name));
    w.line("METHOD = 1");
    w.line("BEGIN BULK");
    w.fields(
        "EIGRL",
        &[
            iv(1),
            Value::Blank,
            Value::Blank,
            iv(cfg.analysis.modes as u32),
        ],
    );
    w.fields(
        "MAT1",
        &[
            iv(MID_STEEL),
            rv(c.youngs_modulus_pa),
            Value::Blank,
            rv(c.poisson),
            rv(c.density_kg_m3),
        ],
    );
    w.fields(
        "MAT1",
        &[
            iv(MID_RIGID),
            rv(c.youngs_modulus_pa),
            Value::Blank,
            rv(c.poisson),
            rv(0.0),
        ],
    );
    let ts = [
        c.bearing_plate_thickness_m,
        c.bearing_plate_thickness_m,
        c.side_plate_thickness_m,
        c.side_plate_thickness_m,
        c.base_plate_thickness_m,
        c.top_plate_thickness_m,
        p.boss_thickness_m,
        p.thickness_m,
    ];
    for (k, t) in ts.iter().enumerate() {
        if *t > 0.0 {
            w.fields(
                "PSHELL",
                &[
                    iv(k as u32 + 1),
                    iv(MID_STEEL),
                    rv(*t),
                    iv(MID_STEEL),
                    Value::Blank,
                    iv(MID_STEEL),
                ],
            );
        }
    }
    let d = s.diameter_m;
    let area = std::f64::consts::PI * d * d / 4.0;
    let inertia = std::f64::consts::PI * d.powi(4) / 64.0;
    w.fields(
        "PBAR",
        &[
            iv(PID_SHAFT),
            iv(MID_STEEL),
            rv(area),
            rv(inertia),
            rv(inertia),
            rv(2.0 * inertia),
        ],
    );
    w.fields(
        "PBAR",
        &[
            iv(PID_ARM),
            iv(MID_RIGID),
            rv(1e-2),
            rv(1e-4),
            rv(1e-4),
            rv(2e-4),
        ],
    );
    // Spokes: stiff only for deflection along the shaft axis (plane 1 holds v = x), pinned
    // at the ring, so the bore keeps its in-plane flexibility.
    w.fields(
        "PBAR",
        &[
            iv(PID_SPOKE),
            iv(MID_RIGID),
            rv(1e-8),
            rv(1e-7),
            rv(1e-12),
            rv(1e-12),
        ],
    );
    if opt.genel_as_celas {
        // x' along the line of action, z' along basic x.
        w.fields(
            "CORD2R",
            &[
                iv(CID_MESH),
                Value::Blank,
                rv(0.0),
                rv(0.0),
                rv(0.0),
                rv(1.0),
                rv(0.0),
                rv(0.0),
                rv(n_dir[0]),
                rv(n_dir[1]),
                rv(n_dir[2]),
            ],
        );
    }
    for (id, x, cd, ps) in &grids.list {
        let mut v = vec![iv(*id), Value::Blank, rv(x[0]), rv(x[1]), rv(x[2])];
        if *cd != 0 || !ps.is_empty() {
            v.push(if *cd != 0 { iv(*cd) } else { Value::Blank });
        }
        if !ps.is_empty() {
            v.push(Value::Int(ps.parse().unwrap_or(0)));
        }
        w.fields("GRID", &v);
    }
    let mut text = w.finish();
    text.push_str(&body.finish());
    text.push_str("ENDDATA\n");
    GearboxDeck {
        text,
        parts: out.parts,
        bearing_grids,
        gear_grids,
        mesh_direction: n_dir,
        n_grids: grids.list.len(),
        n_elements: n_el,
        cards: out.cards,
        casing_grids,
        duplicate_grids,
        welded_edge_grids,
    }
}

/// One shell cell: a CQUAD4 or two CTRIA3.
fn shell(
    out: &mut Out,
    eids: &mut [u32; 8],
    slot: usize,
    pid: u32,
    part: Part,
    n: [u32; 4],
    tri: bool,
) {
    if tri {
        for t in [[n[0], n[1], n[2]], [n[0], n[2], n[3]]] {
            let e = eids[slot];
            eids[slot] += 1;
            out.el(
                "CTRIA3",
                e,
                part,
                vec![iv(e), iv(pid), iv(t[0]), iv(t[1]), iv(t[2])],
            );
        }
    } else {
        let e = eids[slot];
        eids[slot] += 1;
        out.el(
            "CQUAD4",
            e,
            part,
            vec![iv(e), iv(pid), iv(n[0]), iv(n[1]), iv(n[2]), iv(n[3])],
        );
    }
}

fn grids_pos(g: &Grids, id: u32) -> [f64; 3] {
    g.list.iter().find(|e| e.0 == id).map_or([0.0; 3], |e| e.1)
}

/// A GENEL over `ui` (grid, component 1-6) with the stiffness lower triangle `vals`.
fn genel(out: &mut Out, eid: u32, part: Part, ui: &[(u32, u32)], vals: &[f64]) {
    let mut v = vec![iv(eid), Value::Blank];
    for &(gid, c) in ui {
        v.push(iv(gid));
        v.push(iv(c));
    }
    // pad to the end of the line so `K` starts a continuation's field 2
    while v.len() % 8 != 0 {
        v.push(Value::Blank);
    }
    v.push(Value::Text("K".into()));
    v.extend(vals.iter().map(|&x| rv(x)));
    out.el("GENEL", eid, part, v);
}
