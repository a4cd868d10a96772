//! Closed-form verification of the FE core through the whole pipeline (deck -> model ->
//! assembly -> solve -> results). Each test names its source; expected values are computed
//! here from the cited formula, never read from the deck.

use gearfe::cli::run::{run_deck, RunOutput};
use std::path::Path;

const E: f64 = 2.1e11;
const NU: f64 = 0.3;

fn run(path: &str) -> RunOutput {
    match run_deck(Path::new(path)) {
        Ok(o) => o,
        Err(f) => panic!("{path} failed:\n{}", f.render()),
    }
}

fn disp(o: &RunOutput, grid: u32) -> [f64; 6] {
    o.results.subcases[0]
        .displacements
        .iter()
        .find(|d| d.grid == grid)
        .unwrap_or_else(|| panic!("no displacement for grid {grid}"))
        .values()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Every test also checks equilibrium: the SPC-force resultant balances the applied-load
/// resultant, forces and moments about the origin, to 1e-9 relative (statics of the whole
/// structure).
fn assert_balanced(o: &RunOutput) {
    assert_forces_balanced(o);
    for sc in &o.results.subcases {
        let b = sc.extra["moment_balance_relative"].as_f64().unwrap();
        assert!(
            b < 1e-9,
            "subcase {}: reaction moments balance loads only to {b:e}",
            sc.id
        );
    }
}

fn assert_forces_balanced(o: &RunOutput) {
    for sc in &o.results.subcases {
        let b = sc.extra["load_balance_relative"].as_f64().unwrap();
        assert!(
            b < 1e-9,
            "subcase {}: reactions balance loads only to {b:e}",
            sc.id
        );
    }
}

#[test]
fn axial_bar_pl_over_ea() {
    // delta = P L / (E A) (any strength-of-materials text, e.g. Gere & Timoshenko eq. 2-3)
    let o = run("decks/verification/axial_bar_pl_ea.bdf");
    let expected = 1e4 * 2.0 / (E * 1e-4);
    assert!(rel(disp(&o, 11)[0], expected) < 1e-9);
    assert_balanced(&o);
}

#[test]
fn roark_cantilever_tip_load_cbar() {
    // Roark table 8.1 case 1a: y = P L^3 / (3 E I), theta = P L^2 / (2 E I); axial PL/EA;
    // torsion T L / (G J). Values also in tests/data/peer_decks/expected.json (peer header).
    let o = run("tests/data/peer_decks/cbar_cantilever_101.bdf");
    let (l, a, i1, i2, j) = (1.0, 2e-4, 2e-9, 8e-9, 5e-9);
    let g = E / (2.0 * (1.0 + NU));
    let u = disp(&o, 21);
    assert!(rel(u[0], 1000.0 * l / (E * a)) < 1e-9);
    assert!(rel(u[1], 10.0 * l.powi(3) / (3.0 * E * i1)) < 1e-9);
    assert!(rel(u[2], 20.0 * l.powi(3) / (3.0 * E * i2)) < 1e-9);
    assert!(rel(u[3], 1.0 * l / (g * j)) < 1e-9);
    assert!(rel(u[4], -20.0 * l * l / (2.0 * E * i2)) < 1e-9);
    assert!(rel(u[5], 10.0 * l * l / (2.0 * E * i1)) < 1e-9);
    assert_balanced(&o);
}

#[test]
fn pin_flags_make_a_simply_supported_span() {
    // Simply supported beam, central load: delta = P L^3 / (48 E I) (Roark table 8.1 case 1e)
    let o = run("decks/verification/pinned_span_pin_flags.bdf");
    let expected = -1000.0 * 8.0 / (48.0 * E * 8e-9);
    assert!(
        rel(disp(&o, 6)[1], expected) < 1e-9,
        "{:e} vs {expected:e}",
        disp(&o, 6)[1]
    );
    assert_balanced(&o);
}

#[test]
fn spring_chain_series_static() {
    // Springs in series: u_tip = F sum(1/k_i)
    let o = run("decks/verification/spring_chain_static.bdf");
    let expected: f64 = (1..=5).map(|i| 10.0 / (1000.0 * i as f64)).sum();
    assert!(rel(disp(&o, 6)[0], expected) < 1e-12);
    for f in &o.results.subcases[0].element_forces {
        assert!(
            rel(f.values["force"].abs(), 10.0) < 1e-9,
            "spring {} force",
            f.element
        );
    }
    assert_balanced(&o);
}

#[test]
fn genel_equals_equivalent_springs() {
    // u = K^-1 F with K = [[2e6, -5e5], [-5e5, 1e6]], F = (100, 50): the GENEL side (grid 2,
    // basic) and the principal-spring side (grid 12, output in CD = CORD2R 1 at -22.5 deg)
    // must both give it.
    let o = run("decks/verification/genel_vs_springs.bdf");
    let det = 2e6 * 1e6 - 5e5 * 5e5;
    let ux = (1e6 * 100.0 + 5e5 * 50.0) / det;
    let uy = (5e5 * 100.0 + 2e6 * 50.0) / det;
    let u2 = disp(&o, 2);
    assert!(
        rel(u2[0], ux) < 1e-12 && rel(u2[1], uy) < 1e-12,
        "grid 2: {u2:?}"
    );
    let u12 = disp(&o, 12);
    let th = (-22.5f64).to_radians();
    let (bx, by) = (
        th.cos() * u12[0] - th.sin() * u12[1],
        th.sin() * u12[0] + th.cos() * u12[1],
    );
    // 8-column fields hold the principal axes and stiffnesses to 6 significant digits.
    assert!(
        rel(bx, ux) < 2e-5 && rel(by, uy) < 2e-5,
        "grid 12 in basic: ({bx:e}, {by:e})"
    );
    // S = I is translation only, not the rigid-body S of grids 1 m apart, so this GENEL
    // transmits no moment: forces balance, moments cannot.
    assert_forces_balanced(&o);
}

fn patch_test(name: &str) {
    // Constant-strain patch test (Irons; MacNeal & Harder 1985 for the distorted variant):
    // with u = eps x enforced on the boundary of a distorted patch, every interior node must
    // move by eps x and every element must carry sigma = D eps, to round-off.
    let o = run(&format!("decks/verification/patch_{name}.bdf"));
    let eps = [
        [1e-3, 2e-4, -3e-4],
        [2e-4, -5e-4, 1e-4],
        [-3e-4, 1e-4, 4e-4],
    ];
    let read = gearfe::deck::read_deck(Path::new(&format!("decks/verification/patch_{name}.bdf")));
    let mut worst: f64 = 0.0;
    for g in &read.deck.bulk.grids {
        let u = disp(&o, g.id.0);
        for r in 0..3 {
            let exact: f64 = (0..3).map(|s| eps[r][s] * g.x[s]).sum();
            worst = worst.max((u[r] - exact).abs() / 1e-3);
        }
    }
    assert!(
        worst < 1e-10,
        "{name}: displacement error {worst:e} (relative to max strain)"
    );
    // sigma = D eps with Voigt engineering shear strains
    let (lam, mu) = (
        E * NU / ((1.0 + NU) * (1.0 - 2.0 * NU)),
        E / (2.0 * (1.0 + NU)),
    );
    let tr = eps[0][0] + eps[1][1] + eps[2][2];
    let expect = [
        ("sxx", lam * tr + 2.0 * mu * eps[0][0]),
        ("syy", lam * tr + 2.0 * mu * eps[1][1]),
        ("szz", lam * tr + 2.0 * mu * eps[2][2]),
        ("txy", 2.0 * mu * eps[0][1]),
        ("tyz", 2.0 * mu * eps[1][2]),
        ("tzx", 2.0 * mu * eps[2][0]),
    ];
    let scale = lam * tr.abs() + 2.0 * mu * 1e-3;
    let stresses = &o.results.subcases[0].stresses;
    assert!(!stresses.is_empty());
    for s in stresses {
        for (k, v) in expect {
            assert!(
                (s.values[k] - v).abs() < 1e-9 * scale,
                "{name} element {} {k}: {} vs {v}",
                s.element,
                s.values[k]
            );
        }
    }
    assert_balanced(&o);
}

#[test]
fn patch_test_hexa8_distorted() {
    patch_test("hexa8");
}

#[test]
fn patch_test_penta6_distorted() {
    patch_test("penta6");
}

#[test]
fn patch_test_tetra4_distorted() {
    patch_test("tetra4");
}

#[test]
fn patch_test_tetra10_distorted() {
    patch_test("tetra10");
}

#[test]
fn timoshenko_cantilever_hexa8_incompatible_modes() {
    // Timoshenko beam: delta = P L^3 / (3 E I) + P L / (kappa G A), kappa = 5/6 (Timoshenko &
    // Gere, Mechanics of Materials, shear deflection of a rectangular cantilever); L/h = 10.
    let (l, b, h, p): (f64, f64, f64, f64) = (1.0, 0.1, 0.1, 1000.0);
    let i = b * h * h * h / 12.0;
    let g = E / (2.0 * (1.0 + NU));
    let exact = p * l.powi(3) / (3.0 * E * i) + p * l / (5.0 / 6.0 * g * b * h);
    let tip = |o: &RunOutput| {
        let s = &o.results.subcases[0].displacements;
        let tips: Vec<f64> = s
            .iter()
            .filter(|d| d.grid % 21 == 0)
            .map(|d| d.t2)
            .collect();
        tips.iter().sum::<f64>() / tips.len() as f64
    };
    let im = tip(&run("decks/verification/hexa8_cantilever_incompatible.bdf"));
    let full = tip(&run("decks/verification/hexa8_cantilever_full.bdf"));
    assert!(
        rel(im, exact) < 0.02,
        "incompatible modes: {im:e} vs {exact:e} ({:.2} %)",
        100.0 * (im / exact - 1.0)
    );
    // Full integration of a 2-element-thick mesh locks in shear: clearly stiffer.
    assert!(
        full < 0.9 * im,
        "full integration {full:e} should lock against {im:e}"
    );
}

#[test]
fn peer_reference_static_decks_match_closed_forms() {
    // The reference decks of the peer study (tools/peers, copied to tests/data/peer_decks) run
    // unchanged; their closed forms (expected.json, from each deck's header) to 1e-6 relative.
    let exp: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("tests/data/peer_decks/expected.json").unwrap(),
    )
    .unwrap();
    let mut checked = 0;
    for (name, e) in exp.as_object().unwrap() {
        if e["type"] != "static"
            || name.contains("cgap")
            || name.contains("cquad8")
            || name.contains("ctria6")
        {
            continue;
        }
        let o = run(&format!("tests/data/peer_decks/{name}.bdf"));
        let u = disp(&o, e["grid"].as_u64().unwrap() as u32);
        for (k, v) in e["disp"].as_object().unwrap() {
            let c = ["T1", "T2", "T3", "R1", "R2", "R3"]
                .iter()
                .position(|x| x == k)
                .unwrap();
            let v = v.as_f64().unwrap();
            assert!(rel(u[c], v) < 1e-6, "{name} {k}: {:e} vs {v:e}", u[c]);
        }
        assert_forces_balanced(&o);
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} decks checked");
}

#[test]
fn lame_thick_cylinder_plane_strain_hexa8() {
    // Lame solution for a thick cylinder under internal pressure, plane strain
    // (Timoshenko & Goodier, Theory of Elasticity, 3rd ed., sec. 28):
    // u_r(r) = p a^2 (1 + nu) / (E (b^2 - a^2)) ((1 - 2 nu) r + b^2 / r).
    // Quarter ring 8 x 16 x 1 hexa8 (incompatible modes), PLOAD4 on the inner faces; the
    // straight-edged inner facets carry slightly less load than the arc, so 1 % is the bound.
    let (a, b, p) = (0.1, 0.2, 1.0e7);
    let ur = |r: f64| {
        p * a * a * (1.0 + NU) / (E * (b * b - a * a)) * ((1.0 - 2.0 * NU) * r + b * b / r)
    };
    let o = run("decks/verification/lame_thick_cylinder_hexa8.bdf");
    assert_forces_balanced(&o);
    let (nr, nt) = (8u32, 16u32);
    let gid = |i: u32, j: u32| 1 + i + (nr + 1) * j;
    let mut worst: f64 = 0.0;
    for j in 0..=nt {
        for (i, r) in [(0, a), (nr, b)] {
            let d = disp(&o, gid(i, j));
            let th = std::f64::consts::FRAC_PI_2 * j as f64 / nt as f64;
            let radial = d[0] * th.cos() + d[1] * th.sin();
            worst = worst.max(rel(radial, ur(r)));
        }
    }
    assert!(worst < 0.01, "Lame u_r off by {:.3} %", worst * 100.0);
}

/// Peer golden files: the FE-core decks of `tests/golden/peer/make_core_decks.py` were run
/// through MYSTRAN 18.0.0 (`run_mystran.py`, never from the tests) and their displacements
/// committed. Same discrete formulations (CBAR Euler-Bernoulli, CELAS, full-integration hexa8
/// and penta6, tetra4), so the codes must agree to MYSTRAN's printed precision: 1e-6 of the
/// largest translation (rotation) of the deck.
#[test]
fn mystran_golden_core_decks() {
    let names = [
        "core_axial_bar_101",
        "core_pinned_span_101",
        "core_spring_chain_101",
        "core_patch_hexa8_101",
        "core_patch_penta6_101",
        "core_patch_tetra4_101",
        "core_space_frame_cords_101",
    ];
    for name in names {
        let o = run(&format!("tests/golden/peer/decks/{name}.bdf"));
        assert_balanced(&o);
        let text = std::fs::read_to_string(format!("tests/golden/peer/{name}.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let peer = v["displacements"].as_object().unwrap();
        assert!(!peer.is_empty());
        let mut scale = [0.0f64; 2];
        for vals in peer.values() {
            for c in 0..6 {
                let x = vals[c].as_f64().unwrap().abs();
                scale[c / 3] = scale[c / 3].max(x);
            }
        }
        for (gid, vals) in peer {
            let ours = disp(&o, gid.parse().unwrap());
            for c in 0..6 {
                let s = scale[c / 3];
                if s == 0.0 {
                    continue;
                }
                let err = (ours[c] - vals[c].as_f64().unwrap()).abs() / s;
                assert!(
                    err < 1e-6,
                    "{name} grid {gid} component {}: gearfe {:e} vs MYSTRAN {:e} ({err:e} of max)",
                    c + 1,
                    ours[c],
                    vals[c].as_f64().unwrap()
                );
            }
        }
    }
}
