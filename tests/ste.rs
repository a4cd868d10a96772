//! Static transmission error: geometry, rig files, contact solve, verification against closed
//! forms, ISO 6336, thesis trends and the te-cases v5 static records.

use gearfe::dsp;
use gearfe::formats::te_record::{TeRecord, ARCSEC_PER_RAD};
use gearfe::gear::compliance::{self, iso6336};
use gearfe::gear::rig::SolverMethod;
use gearfe::gear::ste::{EvalOptions, SteModel, SteOptions, SteResult};
use gearfe::gear::{Effect, Rig};
use std::path::{Path, PathBuf};

fn deck(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("decks/rigs")
        .join(name)
}

/// A rig deck with text edits (`(from, to)` replacements) applied.
fn rig_with(name: &str, edits: &[(&str, &str)]) -> Rig {
    let mut t = std::fs::read_to_string(deck(name)).unwrap();
    for (a, b) in edits {
        assert!(t.contains(a), "{a} not in {name}");
        t = t.replacen(a, b, 1);
    }
    Rig::from_toml_str(&t, &deck(name)).unwrap_or_else(|e| panic!("{e}"))
}

fn model(rig: &Rig, npm: usize) -> SteModel {
    SteModel::new(
        rig,
        &SteOptions {
            positions_per_mesh: Some(npm),
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn eval(m: &SteModel, t: f64, e: &[Effect]) -> SteResult {
    m.evaluate(t, e, &EvalOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn h1_db(r: &SteResult) -> f64 {
    dsp::db(r.mesh_harmonic_arcsec(1), 1.0)
}

#[test]
fn all_rig_decks_parse_with_thesis_geometry() {
    // Contact ratios: NOTES.md section 1 (1.668 for 32:32, 1.709 for 32:49).
    for (f, eps, revs) in [
        ("thesis-steel-32-32.toml", 1.668, 1),
        ("thesis-nylon-32-32.toml", 1.668, 1),
        ("thesis-steel-32-49.toml", 1.709, 49),
        ("thesis-nylon-32-49.toml", 1.709, 49),
        ("te-cases-steel.toml", 1.668, 1),
        ("te-cases-nylon.toml", 1.668, 1),
    ] {
        let r = Rig::load(&deck(f)).unwrap_or_else(|e| panic!("{e}"));
        assert!((r.geometry.contact_ratio - eps).abs() < 1e-3, "{f}");
        assert_eq!(r.geometry.basic_period_pinion_revs(), revs, "{f}");
        assert!(
            (r.geometry.pinion.base_radius_m - 46.290e-3).abs() < 5e-7,
            "{f}"
        );
        assert_eq!(r.known_errors.len(), 4, "{f}");
        assert!(r.known_errors.iter().all(|e| matches!(
            e,
            Effect::ProfileSlope { .. } | Effect::ProfileCurvature { .. }
        )));
    }
}

#[test]
fn perfect_rigid_involutes_give_zero_te() {
    // Perfect involutes (no effects): the unloaded approach is exactly zero, and as the teeth
    // become rigid (stiffness scale 1e12) the loaded TE vanishes like 1/scale.
    let rig = Rig::load(&deck("thesis-steel-32-32.toml")).unwrap();
    let m = model(&rig, 64);
    let rigid = m
        .evaluate(
            30.0,
            &[],
            &EvalOptions {
                stiffness_scale: 1e12,
                ..Default::default()
            },
        )
        .unwrap();
    assert!(rigid.unloaded_approach_m.iter().all(|&d| d == 0.0));
    eprintln!(
        "rigid: max |TE| = {:.3e} arcsec",
        rigid.te_arcsec.iter().fold(0.0f64, |a, t| a.max(t.abs()))
    );
    assert!(
        rigid.te_arcsec.iter().all(|t| t.abs() < 1e-10),
        "{}",
        rigid.te_pp_arcsec()
    );
    // Elastic case for scale: several arcsec.
    assert!(eval(&m, 30.0, &[]).te_pp_arcsec() > 1.0);
}

#[test]
fn thin_slice_constant_stiffness_gives_the_textbook_square_wave() {
    // Sweeney thin slice, linear contact, perfect gears: pair stiffness c' b constant along the
    // path, so k = c' b in single and 2 c' b in double contact, TE = -F/k r_b1, and the double
    // contact lasts (eps - 1) of each mesh cycle.
    let rig = rig_with(
        "thesis-steel-32-32.toml",
        &[("model = \"weber\"", "model = \"thin_slice\"")],
    );
    let npm = 200;
    let m = model(&rig, npm);
    let r = eval(&m, 50.0, &[]);
    let g = &rig.geometry;
    let kp =
        compliance::iso_c_prime_si(g, &rig.pinion_material, &rig.gear_material) * g.face_width_m;
    let f = 50.0 / g.pinion.base_radius_m;
    let (mut single, mut double) = (0, 0);
    for (i, &k) in r.k_tangent_n_per_m.iter().enumerate() {
        let te_expect = -f / k / g.pinion.base_radius_m * ARCSEC_PER_RAD;
        assert!((r.te_arcsec[i] - te_expect).abs() < 1e-9 * te_expect.abs());
        if (k - kp).abs() < 1e-9 * kp {
            single += 1;
        } else if (k - 2.0 * kp).abs() < 1e-9 * kp {
            double += 1;
        } else {
            panic!("stiffness {k} is neither c'b = {kp} nor 2 c'b");
        }
    }
    let frac = double as f64 / r.k_tangent_n_per_m.len() as f64;
    assert!(
        (frac - (g.contact_ratio - 1.0)).abs() < 1.5 / npm as f64,
        "{frac}"
    );
    assert!(single > 0);
    // The square wave's fundamental: 2 (dTE) sin(pi (eps-1)) / pi.
    let dte = f / kp / 2.0 / g.pinion.base_radius_m * ARCSEC_PER_RAD;
    let h1 =
        2.0 * dte / std::f64::consts::PI * (std::f64::consts::PI * (g.contact_ratio - 1.0)).sin();
    eprintln!(
        "square wave: double-contact fraction {frac:.4} vs eps - 1 = {:.4}; h1 {:.4} vs {h1:.4} \
         arcsec ({:+.2} %)",
        g.contact_ratio - 1.0,
        r.mesh_harmonic_arcsec(1),
        100.0 * (r.mesh_harmonic_arcsec(1) / h1 - 1.0)
    );
    assert!((r.mesh_harmonic_arcsec(1) - h1).abs() < 0.02 * h1);
}

#[test]
fn te_scales_with_load_for_perfect_gears_and_linear_compliance() {
    let rig = Rig::load(&deck("thesis-nylon-32-32.toml")).unwrap();
    let m = model(&rig, 64);
    let a = eval(&m, 30.0, &[]);
    let b = eval(&m, 70.0, &[]);
    let dev = a
        .te_arcsec
        .iter()
        .zip(&b.te_arcsec)
        .map(|(x, y)| (y / x - 70.0 / 30.0).abs())
        .fold(0.0, f64::max);
    eprintln!("load scaling: max |ratio - 7/3| = {dev:.2e}");
    for (x, y) in a.te_arcsec.iter().zip(&b.te_arcsec) {
        assert!((y / x - 70.0 / 30.0).abs() < 1e-9);
    }
}

#[test]
fn exact_and_simplex_agree_on_thesis_steel_and_nylon() {
    // Done-when: agreement to 0.1 % of TE p-p (speed ratio in benches/ste.rs).
    for f in ["thesis-steel-32-32.toml", "thesis-nylon-32-32.toml"] {
        let rig = Rig::load(&deck(f)).unwrap();
        let m = model(&rig, 32);
        let e = rig.all_effects();
        let ex = eval(&m, 50.0, &e);
        let sx = m
            .evaluate(
                50.0,
                &e,
                &EvalOptions {
                    method: Some(SolverMethod::Simplex),
                    ..Default::default()
                },
            )
            .unwrap();
        let pp = ex.te_pp_arcsec();
        let worst = ex
            .te_arcsec
            .iter()
            .zip(&sx.te_arcsec)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{f}: exact vs simplex max diff {:.4} % of p-p {pp:.4} arcsec; iterations {} vs {}",
            100.0 * worst / pp,
            ex.iterations,
            sx.iterations
        );
        assert!(
            worst < 1e-3 * pp,
            "{f}: max diff {worst} arcsec vs p-p {pp}"
        );
        assert!(
            sx.iterations > 5 * ex.iterations,
            "{} vs {}",
            sx.iterations,
            ex.iterations
        );
    }
}

#[test]
fn iso6336_mean_mesh_stiffness_of_the_steel_32_32_pair() {
    // ISO 6336-1:2006 clause 9 (method B), eqs. (95)-(99): q' from the C1..C9 table,
    // c'_th = 1/q', c' = c'_th C_M C_R C_B (C_M = 0.8, C_R = 1 solid, C_B = 0.975 for
    // h_fP = 1.25 m, alpha = 20 deg), c_gamma_alpha = c' (0.75 eps + 0.25), times the material
    // factor E/E_st (E_st = 206 GPa) and the face width. Computed here from the formula.
    let rig = Rig::load(&deck("thesis-steel-32-32.toml")).unwrap();
    let g = &rig.geometry;
    let q = 0.04723 + 0.15551 / 32.0 + 0.25791 / 32.0;
    let cp = (1.0 / q) * 0.8 * 1.0 * 0.975;
    let c_gamma = cp * (0.75 * g.contact_ratio + 0.25) * 1e9 * (210.0 / 206.0);
    let k_iso = c_gamma * g.face_width_m;
    assert!((q - iso6336::q_prime(32.0, 32.0, 0.0, 0.0)).abs() < 1e-15);
    let m = model(&rig, 64);
    let k = eval(&m, 50.0, &[]).mean_stiffness();
    let rel = k / k_iso - 1.0;
    eprintln!(
        "ISO 6336: k_mean {k:.4e} N/m vs c_gamma b {k_iso:.4e} N/m ({:+.1} %)",
        100.0 * rel
    );
    assert!(
        rel.abs() < 0.25,
        "k_mean {k:.4e} vs ISO {k_iso:.4e}: {:.1} %",
        rel * 100.0
    );
}

#[test]
fn nylon_mesh_stiffness_scales_with_youngs_modulus() {
    // Same geometry, E 3.19 vs 210 GPa: with the same Poisson ratio and the contact compliance
    // frozen (the `modulus` effect) the stiffness scales exactly with E ...
    let steel = Rig::load(&deck("thesis-steel-32-32.toml")).unwrap();
    let s = model(&steel, 64);
    let k_s = eval(&s, 50.0, &[]).mean_stiffness();
    let e_ratio = 3.19 / 210.0;
    let soft = Effect::Modulus {
        youngs_modulus_pa: 3.19e9,
        wheel: gearfe::gear::WheelSel::Both,
    };
    let k_soft = eval(&s, 50.0, &[soft]).mean_stiffness();
    assert!((k_soft / k_s / e_ratio - 1.0).abs() < 1e-9);
    // ... and the real nylon pair (nu 0.35; Weber flattening ~ ln(2h/a) with a Hertz half-width
    // 8x wider, so relatively less contact compliance) within 20 % of the E ratio.
    let n = model(&Rig::load(&deck("thesis-nylon-32-32.toml")).unwrap(), 64);
    let ratio = eval(&n, 50.0, &[]).mean_stiffness() / k_s;
    eprintln!("nylon/steel mean stiffness {ratio:.5} vs E ratio {e_ratio:.5}");
    assert!(
        ratio > e_ratio && ratio < 1.2 * e_ratio,
        "{ratio} vs {e_ratio}"
    );
}

#[test]
fn nylon_mesh_harmonic_rises_with_load_like_thesis_fig_6_15() {
    let rig = Rig::load(&deck("thesis-nylon-32-32.toml")).unwrap();
    let m = model(&rig, 64);
    let e = rig.all_effects();
    let h: Vec<f64> = [20.0, 30.0, 40.0, 50.0, 60.0, 70.0]
        .iter()
        .map(|&t| eval(&m, t, &e).mesh_harmonic_arcsec(1))
        .collect();
    eprintln!("nylon mesh harmonic 20..70 N m [arcsec]: {h:.4?}");
    assert!(h.windows(2).all(|w| w[1] > w[0]), "{h:?}");
    // Roughly proportional to load: the elastic part dominates for nylon.
    assert!((h[5] / h[0] - 3.5).abs() < 0.5, "{h:?}");
}

#[test]
fn tip_relief_of_the_right_amount_lowers_the_mesh_harmonic_at_design_load() {
    // Harris map: long linear relief (from the highest point of single contact, xi = 1/eps)
    // of the single-pair deflection at the design load, on both wheels.
    let rig = Rig::load(&deck("thesis-steel-32-32.toml")).unwrap();
    let m = model(&rig, 64);
    let g = &rig.geometry;
    let t_design = 50.0;
    let no = eval(&m, t_design, &[]);
    let k_single = no
        .k_tangent_n_per_m
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let amount = t_design / g.pinion.base_radius_m / k_single;
    let relief = Effect::TipRelief {
        amount_m: amount,
        start_roll_fraction: 1.0 / g.contact_ratio,
        wheel: gearfe::gear::WheelSel::Both,
        shape: gearfe::gear::effects::ReliefShape::Linear,
    };
    let h = |t: f64, e: &[Effect]| eval(&m, t, e).mesh_harmonic_arcsec(1);
    let at_design = h(t_design, std::slice::from_ref(&relief));
    eprintln!(
        "tip relief {:.2} um: h1 at design load {at_design:.4} vs unrelieved {:.4} arcsec \
         ({:.1} %)",
        amount * 1e6,
        no.mesh_harmonic_arcsec(1),
        100.0 * at_design / no.mesh_harmonic_arcsec(1)
    );
    assert!(
        at_design < 0.35 * no.mesh_harmonic_arcsec(1),
        "{at_design} vs {}",
        no.mesh_harmonic_arcsec(1)
    );
    // V shape around the design load.
    assert!(h(15.0, std::slice::from_ref(&relief)) > at_design);
    assert!(h(120.0, std::slice::from_ref(&relief)) > at_design);
}

#[test]
fn misalignment_lowers_mean_mesh_stiffness_once_the_face_is_partly_in_contact() {
    let rig = Rig::load(&deck("thesis-steel-32-32.toml")).unwrap();
    let m = model(&rig, 32);
    let aligned = eval(&m, 50.0, &[]);
    // 1/5000 across 23.5 mm = 4.7 um, about the deflection: part of the face opens.
    let mis = Effect::Misalignment {
        slope_m_per_m: 2e-4,
        centre_slope_m_per_m: 0.0,
    };
    let tilted = eval(&m, 50.0, &[mis]);
    eprintln!(
        "misalignment 1/5000: mean stiffness {:+.1} %",
        100.0 * (tilted.mean_stiffness() / aligned.mean_stiffness() - 1.0)
    );
    assert!(tilted.mean_stiffness() < 0.95 * aligned.mean_stiffness());
    // Partly in contact: the face end with the positive gap (y > b/2) carries no load at some
    // roll positions (single contact keeps it closed, double contact opens it).
    let nf = tilted.face_y_m.len();
    let last = |m: usize| tilted.contact_pattern_n_per_m[m * nf + nf - 1];
    let first = |m: usize| tilted.contact_pattern_n_per_m[m * nf];
    let rows = tilted.pattern_s_m.len();
    assert!(
        (0..rows).any(|m| last(m) == 0.0),
        "the y = b end should open somewhere"
    );
    assert!(
        (0..rows).all(|m| first(m) > 0.0),
        "the y = 0 end carries load everywhere"
    );
    // A tiny misalignment (face fully in contact) changes the stiffness very little.
    let small = Effect::Misalignment {
        slope_m_per_m: 1e-6,
        centre_slope_m_per_m: 0.0,
    };
    let k_small = eval(&m, 50.0, &[small]).mean_stiffness();
    assert!((k_small / aligned.mean_stiffness() - 1.0).abs() < 1e-3);
}

fn record_h1(path: &Path) -> (f64, TeRecord) {
    let (r, _) = TeRecord::read(path).unwrap();
    let x = r.te_demeaned();
    (dsp::order_component(&x, 1.0, 32.0).amplitude, r)
}

#[test]
fn te_cases_v5_first_mesh_harmonic_within_3_db_after_stiffness_calibration() {
    // The v5 slow-roll records (tests/data/te-cases, copied from the shared te-cases with the
    // rig's known profile errors in decks/rigs/te-cases-steel.toml): one global stiffness
    // scale is calibrated (golden section on the worst dB error), then every load's first
    // mesh harmonic must be within 3 dB.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/te-cases");
    let loads = [30.0, 40.0, 70.0];
    let meas: Vec<f64> = loads
        .iter()
        .map(|t| record_h1(&dir.join(format!("v5-steel-static-{t}nm.csv"))).0)
        .collect();
    let rig = Rig::load(&deck("te-cases-steel.toml")).unwrap();
    let m = model(&rig, 32);
    let e = rig.all_effects();
    let worst = |s: f64| -> f64 {
        loads
            .iter()
            .zip(&meas)
            .map(|(&t, &h)| {
                let r = m
                    .evaluate(
                        t,
                        &e,
                        &EvalOptions {
                            stiffness_scale: s,
                            ..EvalOptions::fast()
                        },
                    )
                    .unwrap();
                (h1_db(&r) - dsp::db(h, 1.0)).abs()
            })
            .fold(0.0, f64::max)
    };
    let (mut a, mut b) = (0.5f64.ln(), 3.0f64.ln());
    let gr = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..40 {
        let c = b - gr * (b - a);
        let d = a + gr * (b - a);
        if worst(c.exp()) < worst(d.exp()) {
            b = d;
        } else {
            a = c;
        }
    }
    let s = (0.5 * (a + b)).exp();
    let w = worst(s);
    eprintln!("v5: stiffness scale {s:.4}, worst first-harmonic error {w:.3} dB");
    assert!(
        w < 3.0,
        "worst first-harmonic error {w:.2} dB at stiffness scale {s:.3}"
    );
}

#[test]
fn thesis_misalignment_cases_1_in_500() {
    // Thesis section 6.3: 1/500 angular misalignment changed the steel TE by < 1 % and the
    // nylon tooth-mesh TE by +13.8 % (simulated) / +12.3 % (measured). This model predicts the
    // reverse (docs/STE.md explains): with rigid shafts, 1/500 over 23.5 mm is a 47 um gap
    // across the face, far above the steel deflection (about 4 um: the face goes partly out of
    // contact, the mesh harmonic more than doubles) and far below the nylon deflection (about
    // 200 um: the face stays in contact, and a linear compliance symmetric about mid-face makes
    // an antisymmetric gap leave TE unchanged).
    let mis = |s: f64, c: f64| Effect::Misalignment {
        slope_m_per_m: s,
        centre_slope_m_per_m: c,
    };
    let change = |f: &str, t: f64, m: Effect| -> (f64, f64) {
        let rig = Rig::load(&deck(f)).unwrap();
        let md = model(&rig, 64);
        let mut e = rig.all_effects();
        let a = eval(&md, t, &e);
        e.push(m);
        let b = eval(&md, t, &e);
        (
            b.mesh_harmonic_arcsec(1) / a.mesh_harmonic_arcsec(1) - 1.0,
            b.mean_stiffness() / a.mean_stiffness() - 1.0,
        )
    };
    let (h, k) = change("thesis-steel-32-32.toml", 70.0, mis(0.002, 0.0));
    eprintln!(
        "steel, plane of action: h1 {:+.1} %, k {:+.1} %",
        100.0 * h,
        100.0 * k
    );
    assert!(h > 1.0 && k < -0.4, "steel, plane of action: {h} {k}");
    let (h, k) = change("thesis-steel-32-32.toml", 70.0, mis(0.0, 0.002));
    eprintln!(
        "steel, plane of axes: h1 {:+.1} %, k {:+.1} %",
        100.0 * h,
        100.0 * k
    );
    assert!(h > 0.3 && k < -0.2, "steel, plane of axes: {h} {k}");
    let (h, k) = change("thesis-nylon-32-32.toml", 40.0, mis(0.002, 0.0));
    eprintln!("nylon, plane of action: h1 {:+.2e}, k {:+.2e}", h, k);
    assert!(h.abs() < 1e-3 && k.abs() < 1e-6, "nylon: {h} {k}");
}

#[test]
fn analytic_compliance_files_reproduce_the_analytic_model() {
    // The generator writes the Weber model as tooth-compliance/1 (25 radii x 9 face points);
    // the file source, at the file's face points, must give the analytic model's TE to 0.5 %
    // of p-p (only the radius interpolation differs) and the same mean stiffness to 0.2 %.
    let rig = Rig::load(&deck("thesis-steel-32-32.toml")).unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ste-compliance-roundtrip");
    let files = compliance::write_analytic_files(&rig, &dir, 25, 9).unwrap();
    let (file, _) = gearfe::formats::compliance::ToothComplianceFile::read(&files[0]).unwrap();
    assert_eq!(file.points.len(), 225);
    let edits = [(
        "model = \"weber\"",
        format!(
            "model = \"file\"\npinion_file = \"{}\"\ngear_file = \"{}\"",
            files[0].display(),
            files[1].display()
        ),
    )];
    let edits: Vec<(&str, &str)> = edits.iter().map(|(a, b)| (*a, b.as_str())).collect();
    let frig = rig_with("thesis-steel-32-32.toml", &edits);
    let analytic = model(&rig, 64);
    let from_file = model(&frig, 64);
    assert_eq!(from_file.face_y_m.len(), 9);
    let e = rig.all_effects();
    let a = eval(&analytic, 50.0, &e);
    let b = eval(&from_file, 50.0, &e);
    let pp = a.te_pp_arcsec();
    let worst = a
        .te_arcsec
        .iter()
        .zip(&b.te_arcsec)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 5e-3 * pp, "max diff {worst} vs p-p {pp}");
    assert!((b.mean_stiffness() / a.mean_stiffness() - 1.0).abs() < 2e-3);
}

#[test]
fn periodic_shortcut_equals_the_full_solve() {
    let rig = Rig::load(&deck("thesis-steel-32-32.toml")).unwrap();
    let m = model(&rig, 32);
    let mut e = rig.all_effects();
    e.push(Effect::EccentricityGear {
        amplitude_m: 5e-6,
        phase_rad: 0.3,
    });
    let a = eval(&m, 40.0, &e);
    let b = m
        .evaluate(
            40.0,
            &e,
            &EvalOptions {
                periodic_shortcut: false,
                ..Default::default()
            },
        )
        .unwrap();
    for (x, y) in a.te_arcsec.iter().zip(&b.te_arcsec) {
        assert!((x - y).abs() < 1e-9 * a.te_pp_arcsec());
    }
}

#[test]
fn eccentricity_gives_a_once_per_rev_te_of_amplitude_over_base_radius() {
    // A runout A projected on the line of action is a uniform gap offset: the TE gains
    // A / r_b1 rad (in arcsec) at pinion order 1, for a pinion eccentricity; for the gear at
    // gear order 1 = pinion order z1/z2 (32:49: the basic period of 49 pinion revs has 32 gear
    // revs).
    let rig = Rig::load(&deck("thesis-steel-32-49.toml")).unwrap();
    let m = model(&rig, 8);
    let a = 10e-6;
    let rb1 = rig.geometry.pinion.base_radius_m;
    let r = eval(
        &m,
        40.0,
        &[Effect::EccentricityPinion {
            amplitude_m: a,
            phase_rad: 0.0,
        }],
    );
    assert_eq!(r.pinion_revs, 49);
    let want = a / rb1 * ARCSEC_PER_RAD;
    let l = dsp::order_component(&r.te_arcsec, 49.0, 1.0);
    assert!(
        (l.amplitude - want).abs() < 1e-6 * want,
        "{} vs {want}",
        l.amplitude
    );
    // TE = -delta / r_b1: the gap a cos(theta) appears with phase pi.
    assert!((l.phase.abs() - std::f64::consts::PI).abs() < 1e-6);
    let r = eval(
        &m,
        40.0,
        &[Effect::EccentricityGear {
            amplitude_m: a,
            phase_rad: 0.0,
        }],
    );
    let l = dsp::order_component(&r.te_arcsec, 49.0, 32.0 / 49.0);
    assert!((l.amplitude - want).abs() < 1e-6 * want);
}

#[test]
fn random_pitch_errors_spread_te_over_all_shaft_orders_and_sum_to_zero() {
    let rig = Rig::load(&deck("thesis-steel-32-32.toml")).unwrap();
    let m = model(&rig, 32);
    let pe = Effect::PitchErrorRandom {
        std_m: 3e-6,
        wheel: gearfe::gear::WheelSel::Pinion,
        seed: 7,
        values_m: None,
    };
    let base = eval(&m, 40.0, &[]);
    let r = eval(&m, 40.0, &[pe]);
    let s = r.spectrum();
    // Perfect gears: only mesh harmonics; with pitch errors the low orders carry TE.
    let low: f64 = s[1..16].iter().map(|l| l.amplitude).sum();
    let low0: f64 = base.spectrum()[1..16].iter().map(|l| l.amplitude).sum();
    assert!(low0 < 1e-9 && low > 0.5, "{low0} {low}");
}

#[test]
fn a_damaged_tooth_lowers_the_stiffness_only_while_it_is_in_mesh() {
    let rig = Rig::load(&deck("thesis-steel-32-32.toml")).unwrap();
    let m = model(&rig, 32);
    let dmg = Effect::ToothDamage {
        tooth_index: 7,
        stiffness_loss: 0.4,
        wheel: gearfe::gear::WheelSel::Pinion,
    };
    let a = eval(&m, 40.0, &[]);
    let b = eval(&m, 40.0, &[dmg]);
    let npm = 32;
    let eps = rig.geometry.contact_ratio;
    for i in 0..a.theta_rad.len() {
        // Mesh k = 7 is in contact for positions 7 npm ..= 7 npm + eps npm.
        let in_mesh = i >= 7 * npm && (i as f64) <= (7.0 + eps) * npm as f64;
        let rel = b.k_tangent_n_per_m[i] / a.k_tangent_n_per_m[i];
        if in_mesh {
            assert!(rel < 0.95, "position {i}: {rel}");
        } else {
            assert!((rel - 1.0).abs() < 1e-12, "position {i}: {rel}");
        }
    }
}

#[test]
fn nonlinear_hertz_contact_stiffens_with_load() {
    // Hertzian approach ~ w (c1 + c2 ln(1/w)): the tangent stiffness rises with load, and the
    // TE per unit load falls.
    let rig = rig_with(
        "thesis-steel-32-32.toml",
        &[("contact = \"fixed\"", "contact = \"nonlinear\"")],
    );
    let m = model(&rig, 16);
    assert!(!m.linear);
    let a = eval(&m, 20.0, &[]);
    let b = eval(&m, 80.0, &[]);
    assert!(b.mean_stiffness() > 1.01 * a.mean_stiffness());
    let per_load = |r: &SteResult| r.te_arcsec.iter().sum::<f64>() / r.torque_nm;
    assert!(per_load(&b).abs() < per_load(&a).abs());
}

#[test]
fn mesh_excitation_tables_satisfy_ozguven_houser() {
    // y_s - e = W0 / k_secant at every position, and k_mean is the mean tangent stiffness.
    let rig = Rig::load(&deck("thesis-steel-32-32.toml")).unwrap();
    let m = model(&rig, 32);
    let r = eval(&m, 40.0, &rig.all_effects());
    let x = r.excitation();
    for i in 0..x.y_s_m.len() {
        let lhs = x.y_s_m[i] - x.e_m[i];
        assert!((lhs - x.w0_n / x.k_secant_n_per_m[i]).abs() < 1e-12 * lhs.abs());
    }
    assert!((x.k_mean_n_per_m - r.mean_stiffness()).abs() < 1e-6 * x.k_mean_n_per_m);
    assert!((x.mesh_phase[32] - 1.0).abs() < 1e-12);
}

#[test]
fn gearfe_ste_cli_writes_record_tables_plots_and_summary() {
    use clap::Parser;
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ste-cli");
    let _ = std::fs::remove_dir_all(&out);
    let cli = gearfe::cli::Cli::try_parse_from([
        "gearfe",
        "ste",
        deck("thesis-steel-32-32.toml").to_str().unwrap(),
        "--sweep-torque",
        "30:50:20",
        "--positions-per-mesh",
        "16",
        "--with",
        "tip_relief=amount_m=5e-6",
        "--no-png",
        "--out",
        out.to_str().unwrap(),
    ])
    .unwrap();
    assert_eq!(
        gearfe::cli::dispatch(&cli).unwrap(),
        gearfe::cli::Outcome::Success
    );
    let (rec, warn) = TeRecord::read(&out.join("ste-30nm.csv")).unwrap();
    assert!(warn.is_empty(), "{warn:?}");
    assert_eq!(rec.te_arcsec.len(), 32 * 16);
    assert_eq!(rec.pinion_torque_nm, 30.0);
    // Same numbers as the library call with the same effects.
    let m = model(&Rig::load(&deck("thesis-steel-32-32.toml")).unwrap(), 16);
    let mut e = Rig::load(&deck("thesis-steel-32-32.toml"))
        .unwrap()
        .all_effects();
    e.push(Effect::parse_with("tip_relief=amount_m=5e-6").unwrap());
    let r = eval(&m, 30.0, &e);
    assert!((rec.te_arcsec[5] - r.te_arcsec[5]).abs() < 1e-5);
    for f in [
        "ste-50nm-table.csv",
        "ste-50nm-excitation.csv",
        "ste-50nm-spectrum.csv",
        "ste-50nm-pattern.csv",
        "ste-50nm.svg",
        "ste-sweep.csv",
        "ste-sweep.svg",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let svg = std::fs::read_to_string(out.join("ste-50nm.svg")).unwrap();
    assert!(svg.contains("pinion tooth number") && svg.contains("dB re 1 arcsec"));
    let js: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("ste-summary.json")).unwrap())
            .unwrap();
    assert_eq!(js["runs"].as_array().unwrap().len(), 2);
    let pp = js["runs"][0]["te_pp_arcsec"].as_f64().unwrap();
    assert!((pp - r.te_pp_arcsec()).abs() < 1e-9);
}

#[test]
fn bad_rig_and_effect_input_is_reported_with_location() {
    let e = Rig::from_toml_str(
        &std::fs::read_to_string(deck("thesis-steel-32-32.toml"))
            .unwrap()
            .replacen("face_width_m = 0.0235", "face_width_m = 23.5", 1),
        Path::new("bad.toml"),
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("bad.toml:"), "{e}");
    assert!(
        e.message.contains("face_width_m") && e.message.contains("metres"),
        "{e}"
    );
    let m = model(&Rig::load(&deck("thesis-steel-32-32.toml")).unwrap(), 8);
    let err = m
        .evaluate(
            40.0,
            &[Effect::AccumulatedPitch {
                wheel: gearfe::gear::WheelSel::Pinion,
                values_m: vec![1e-6; 5],
            }],
            &EvalOptions::default(),
        )
        .unwrap_err();
    assert!(err.to_string().contains("accumulated_pitch"), "{err}");
    assert!(m.evaluate(-1.0, &[], &EvalOptions::default()).is_err());
}
