//! Tooth compliance from FE (issue 10): C_B from the 3D single tooth + rim (full ring), C_c from
//! the 2D plane-strain contact models, the tooth-compliance/1 file read back by the static TE
//! solver. Coarse meshes (refine 1, the thesis' 35 points) keep every test to seconds; the
//! refinement study is `#[ignore]`d (run it with `--ignored`; its table is in
//! docs/VERIFICATION.md, "Tooth compliance").

use gearfe::formats::compliance::ToothComplianceFile;
use gearfe::gear::compliance::iso_mesh_stiffness;
use gearfe::gear::fe_compliance::{self as fe, FeSpec, WheelRun};
use gearfe::gear::geometry::{GearData, PairGeometry, WheelGeometry};
use gearfe::gear::rig::Rig;
use gearfe::gear::ste::{EvalOptions, SteModel, SteOptions};
use gearfe::gear::tooth::{Section, SectionSpec, ToothProfile, DEFAULT_RACK_TIP_RADIUS_COEFF};
use gearfe::gear::Wheel;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn rig(name: &str) -> Rig {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("decks/rigs")
        .join(name);
    Rig::load(&p).unwrap()
}

/// Thesis design load for C_c: 70 Nm (fig. 3.11).
const DESIGN_TORQUE_NM: f64 = 70.0;

/// The pinion's default 3D + 2D compliance run at the design torque, 5 contact positions.
fn pinion_run(r: &Rig) -> WheelRun {
    fe::run_wheel(
        r,
        Wheel::Pinion,
        &FeSpec::default(),
        DESIGN_TORQUE_NM,
        5,
        ("deck.bdf", "mesh.bdf"),
        &|_| {},
    )
    .unwrap()
}

fn steel_run() -> &'static (Rig, WheelRun) {
    static RUN: OnceLock<(Rig, WheelRun)> = OnceLock::new();
    RUN.get_or_init(|| {
        let r = rig("thesis-steel-32-32.toml");
        let run = pinion_run(&r);
        (r, run)
    })
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gearfe-compliance-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn iso6336_c_prime_and_weber_banaschek_single_pair_stiffness_thesis_steel() {
    // Thesis steel tooth (module 3.0788 mm, 32 teeth, 20 deg, face 23.5 mm): the single-pair
    // stiffness of two FE teeth (C_B under a uniform line load at the pitch-nearest profile
    // point + C_c at 70 Nm, both teeth) against
    // - ISO 6336-1:2006 clause 9 (method B), c' = c'_th C_M C_R C_B with q' from table 8
    //   (gear-domain.md section 2.1): 12.97 N/(mm um) for 32:32, x = 0, solid blanks, x
    //   E / E_steel = 210 / 206 for the rig's steel = 13.22;
    // - Weber & Banaschek (1953) type tooth: energy-method bending/shear/compression on the
    //   real profile + Sainsot et al. (2004) foundation + Weber's (1949) flattening to the
    //   centre line (gear::compliance::tooth_parts, gear-domain.md section 2.3).
    // Both within 20 % (issue 10).
    let (r, run) = steel_run();
    let ps = fe::pitch_summary(r, run);
    let c_fe = ps.fe_pair_stiffness * 1e-9;
    let c_iso = ps.iso_c_prime * 1e-9;
    let c_web = ps.weber_pair_stiffness * 1e-9;
    assert!(
        (c_iso - 12.97 * 210.0 / 206.0).abs() < 0.02,
        "ISO c' {c_iso}"
    );
    assert!(
        (c_fe / c_iso - 1.0).abs() < 0.20,
        "FE {c_fe:.3} vs ISO c' {c_iso:.3} N/(mm um)"
    );
    assert!(
        (c_fe / c_web - 1.0).abs() < 0.20,
        "FE {c_fe:.3} vs Weber-type {c_web:.3} N/(mm um)"
    );
    // Body part alone against the Weber-type tooth (same reference: the centre line).
    let rb = ps.fe_body_m2_per_n / ps.weber_body_m2_per_n;
    assert!((rb - 1.0).abs() < 0.25, "body FE / Weber-type = {rb:.3}");
}

#[test]
fn c_b_symmetric_about_face_middle_without_the_shortcut() {
    // Mirror symmetry of the mesh about z = b/2: C(a,f; c,g) = C(a,F-1-f; c,F-1-g) to 1e-6 of
    // the largest entry, solved without the face-symmetry shortcut (all 35 loads); the
    // shortcut then reproduces the full solve.
    let r = rig("thesis-steel-32-32.toml");
    let m = &r.pinion_material;
    let full = fe::body_compliance(
        &r.geometry,
        Wheel::Pinion,
        m,
        &FeSpec {
            use_symmetry: false,
            ..FeSpec::default()
        },
        "sym",
        &|_| {},
    )
    .unwrap();
    let n = full.n();
    let nf = full.deck.n_face;
    let cmax = full.c.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mirror = |i: usize| (i / nf) * nf + (nf - 1 - i % nf);
    let mut worst: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            worst = worst.max((full.at(i, j) - full.at(mirror(i), mirror(j))).abs() / cmax);
        }
    }
    assert!(worst < 1e-6, "face symmetry defect {worst:.3e}");
    let (_, half) = steel_run();
    let mut diff: f64 = 0.0;
    for k in 0..n * n {
        diff = diff.max((half.body.c[k] - full.c[k]).abs() / cmax);
    }
    assert!(diff < 1e-9, "shortcut vs full {diff:.3e}");
    // 35 loads -> 20 solves with the shortcut (5 profile x 4 face positions).
    assert_eq!(full.stats.solves, 35);
    assert_eq!(half.body.stats.solves, 20);
}

#[test]
fn c_b_maxwell_betti_and_shape() {
    // Reciprocity holds exactly for displacements at the load points; C_B measures at the
    // mid-plane points B, so it is only nearly symmetric (thesis eq. 3.6: the reader uses the
    // symmetric part). Diagonal grows from root to tip (cantilever) and decays across the face.
    let (_, run) = steel_run();
    let b = &run.body;
    let n = b.n();
    let nf = b.deck.n_face;
    let mut worst: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            let s = (b.at(i, i) * b.at(j, j)).sqrt();
            worst = worst.max((b.at(i, j) - b.at(j, i)).abs() / s);
        }
    }
    assert!(worst < 0.10, "asymmetry {worst:.3}");
    let mid = nf / 2;
    for a in 1..b.deck.n_profile {
        assert!(b.at(a * nf + mid, a * nf + mid) > b.at((a - 1) * nf + mid, (a - 1) * nf + mid));
    }
    let a = 2;
    assert!(b.at(a * nf + mid, a * nf + mid) > b.at(a * nf + mid, a * nf + mid + 1));
    assert!(b.at(a * nf + mid, a * nf + mid + 1) > b.at(a * nf + mid, a * nf + mid + 3));
}

#[test]
fn contact_compliance_vs_palmgren_johnson_weber_at_70_nm() {
    // Fig. 3.11 analogue: the local approach of one tooth at 70 Nm (w = T / (r_b b) =
    // 64.3 N/mm) at 5 positions from root to tip, from the 2D tooth-pair gap-contact solves
    // (SOL 106), against
    // - Weber (1949): surface to the tooth centre line, plane strain (gear-domain.md 2.3(c)) --
    //   the FE reference points (A to the mid-plane point B), so the closest match (measured
    //   +1.9..+10.9 %, the FE tooth is finite where Weber's is a half-plane);
    // - Johnson (Contact Mechanics 1985, eq. 5.33 form): approach of the cylinder's far field
    //   at the centre of curvature rho, a deeper reference point -> larger;
    // - Palmgren (1959) empirical roller formula (half the two-body approach): no reference
    //   point of its own.
    let (r, run) = steel_run();
    let c = &run.contact;
    assert_eq!(c.method, "fe-gap");
    let g = &r.geometry;
    let m = &r.pinion_material;
    let w = c.line_load_n_per_m;
    assert!((w - 70.0 / g.pinion.base_radius_m / 0.0235).abs() < 1e-6);
    for (k, &rr) in c.radii_m.iter().enumerate() {
        let s = g.s_at_radius(Wheel::Pinion, rr);
        let rho = g.curvature_radius_at(Wheel::Pinion, s);
        let refs = fe::hertz_refs(m, w, c.half_width_m[k], rho, c.h_centre_m[k], 0.0235);
        let fe_c = c.compliance_m2_per_n[k];
        assert!(
            (fe_c / refs.weber - 1.0).abs() < 0.15,
            "position {k}: FE {fe_c:.4e} vs Weber {:.4e}",
            refs.weber
        );
        assert!(refs.johnson > fe_c, "position {k}");
        // The gap solve's contact half-width (second moment of the gap forces) is Hertz's
        // a = sqrt(4 w R* / (pi E*)) (Johnson 1985 eq. 4.43) to a few per cent.
        let ar = c.fe_half_width_m[k] / c.half_width_m[k];
        assert!(
            (ar - 1.0).abs() < 0.06,
            "position {k}: a FE / Hertz {ar:.4}"
        );
    }
    // Nonlinear in load: the approach per unit load falls with load (a grows as sqrt(w)).
    let d = &c.deflection_m[2];
    let l = &c.line_loads_n_per_m;
    assert!(d[0] / l[0] > d[l.len() - 1] / l[l.len() - 1]);
}

#[test]
fn gap_contact_c_c_equals_the_hertz_pressure_model() {
    // The elastic contact of two involute flanks (locally two cylinders) has the Hertz
    // pressure (Johnson 1985, sec. 4.2), so the tooth-pair gap solve and the single tooth
    // loaded by that pressure must give the same A-B approach: measured within 0.6 % for
    // steel at 70 Nm at all 5 positions.
    let (_, run) = steel_run();
    let (a, b) = (&run.contact, &run.contact_hertz);
    assert_eq!(a.radii_m, b.radii_m);
    for k in 0..a.radii_m.len() {
        let q = a.compliance_m2_per_n[k] / b.compliance_m2_per_n[k];
        assert!(
            (q - 1.0).abs() < 0.02,
            "position {k}: gap / Hertz pressure {q:.4}"
        );
        for j in 0..a.line_loads_n_per_m.len() {
            let q = a.deflection_m[k][j] / b.deflection_m[k][j];
            assert!((q - 1.0).abs() < 0.03, "position {k}, load {j}: {q:.4}");
        }
    }
    // Same solve, other tooth: for the 1:1 pair the mate's approach at the conjugate point
    // mirrors this tooth's along the path (root <-> tip) to 2 %.
    let n = a.radii_m.len();
    for k in 0..n {
        let q = a.mate_compliance_m2_per_n[k] / a.compliance_m2_per_n[n - 1 - k];
        assert!(
            (q - 1.0).abs() < 0.03,
            "position {k}: mate / mirrored {q:.4}"
        );
    }
}

#[test]
fn gap_contact_deck_runs_under_gearfe_run_sol_106() {
    // decks/gear/thesis-steel-32-32-pinion-contact.bdf is the middle-position tooth-pair deck
    // `gearfe compliance` writes (SOL 106, CGAP): read back and run as `gearfe run` does, its
    // total gap force is the design line load 64.3 N/mm (70 Nm / (r_b b)) to the solve
    // tolerance 0.2 %, and the emitted sample deck is the same model.
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("decks/gear/thesis-steel-32-32-pinion-contact.bdf");
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("SOL 106") && text.contains("CGAP"));
    let o = gearfe::cli::run::run_deck(&p).unwrap_or_else(|f| panic!("{}", f.render()));
    let s = &o.results.subcases[0];
    let gaps = &s.nonlinear.as_ref().unwrap().gaps;
    let f: f64 = gaps.iter().map(|g| g.axial_force.max(0.0)).sum();
    let (r, run) = steel_run();
    let w = fe::design_line_load(&r.geometry, DESIGN_TORQUE_NM) * 1e-3;
    assert!(
        (f / w - 1.0).abs() < 2e-3,
        "deck gap force {f:.4} N/mm vs {w:.4}"
    );
    let lines = |t: &str| t.lines().filter(|l| l.starts_with("CGAP")).count();
    assert_eq!(lines(&text), lines(&run.contact.sample_deck));
}

#[test]
fn local_part_relative_to_the_body_part() {
    // Thesis: local (Hertzian) part below about 20 % of the body part. Here the local part
    // of one tooth at 70 Nm is compared with its body compliance along the profile; with the
    // Weber reference point (tooth centre line) it is larger near the root, where the body
    // is stiff, and below 20 % towards the tip (docs/COMPLIANCE.md explains the difference:
    // the thesis' 2D model measured B on a coarser mesh and at a different reference).
    let (_, run) = steel_run();
    let nf = run.body.deck.n_face;
    let ratios: Vec<f64> = (0..run.body.deck.n_profile)
        .map(|a| {
            let q = run.body.line_load_compliance(a);
            let r = run.body.deck.points[a * nf].radius_m;
            let k = run
                .contact
                .radii_m
                .iter()
                .position(|x| (x - r).abs() < 1e-3)
                .unwrap();
            run.contact.compliance_m2_per_n[k] / q
        })
        .collect();
    // Decreasing from root to tip; tip below 20 %.
    for k in 1..ratios.len() {
        assert!(ratios[k] < ratios[k - 1], "{ratios:?}");
    }
    assert!(*ratios.last().unwrap() < 0.20, "{ratios:?}");
}

/// Mean tangent mesh stiffness [N/m] of the static TE solver reading `file` for both wheels
/// of `r` at `torque` N m, with the rig's flank errors (`errors`) or ideal flanks.
fn ste_mean_stiffness(r: &Rig, file: &Path, torque: f64, errors: bool) -> f64 {
    ste_mean_stiffness_with(r, file, torque, errors, false)
}

/// The same, optionally with the pairs independent (no rim coupling).
fn ste_mean_stiffness_with(
    r: &Rig,
    file: &Path,
    torque: f64,
    errors: bool,
    independent_pairs: bool,
) -> f64 {
    let rf = fe::rig_with_files(r, file, file).unwrap();
    let opts = SteOptions {
        independent_pairs,
        ..SteOptions::default()
    };
    let model = SteModel::new(&rf, &opts).unwrap();
    // The only remark allowed: C_B measured at the mid-plane points B is not exactly
    // symmetric (reciprocity holds at the load points A); the reader uses its symmetric part.
    assert!(
        model.warnings.iter().all(|w| w.contains("not symmetric")),
        "{:?}",
        model.warnings
    );
    let eff = if errors { rf.all_effects() } else { Vec::new() };
    model
        .evaluate(torque, &eff, &EvalOptions::fast())
        .unwrap()
        .mean_stiffness()
}

/// `run` with its contact table recomputed by a new FE tooth-pair run at design line load `w`
/// [N/m] (pinion of `r`, its own materials), its file rebuilt and written to `path`.
fn with_contact_at(r: &Rig, run: &WheelRun, w: f64, tag: &str, path: &Path) -> WheelRun {
    let contact = fe::contact_compliance_gap(
        &r.geometry,
        Wheel::Pinion,
        &r.pinion_material,
        &r.gear_material,
        &FeSpec::default(),
        &fe::PairContactSpec::default(),
        5,
        w,
        tag,
        &|_| {},
    )
    .unwrap();
    let mut out = run.clone();
    out.file = fe::compliance_file(
        &run.body,
        &contact,
        &r.pinion_material,
        "deck.bdf",
        "mesh.bdf",
    );
    out.contact = contact;
    out.file.write(path).unwrap();
    out
}

/// The 3D body compliance of `r`'s pinion with `spec`.
fn pinion_body(r: &Rig, spec: &FeSpec) -> fe::BodyResult {
    fe::body_compliance(
        &r.geometry,
        Wheel::Pinion,
        &r.pinion_material,
        spec,
        "body",
        &|_| {},
    )
    .unwrap()
}

fn plane_modulus(m: &gearfe::gear::rig::Material) -> f64 {
    m.youngs_modulus_pa / (1.0 - m.poisson_ratio.powi(2))
}

#[test]
fn ste_reads_fe_files_steel_and_nylon_mean_stiffness_vs_iso_c_gamma() {
    // The static TE solver reads the emitted tooth-compliance/1 files; steel and nylon are
    // separate FE runs (E, nu from each rig: 210 GPa / 0.3, 3.19 GPa / 0.35 as
    // te-cases/README.md, not scaled by hand). Reference: ISO 6336-1 c_gamma_alpha =
    // c' (0.75 eps_alpha + 0.25) b, E-scaled by E_mean / E_steel (clause 9; gear-domain.md 2.1).
    // Limit 25 % (issue 10). "Mean mesh stiffness" = mean over the mesh cycle of the tangent
    // dF/d delta within the theoretical path (the STE has no extended contact, ISO's eps_alpha
    // is the theoretical one, so both sides count the same pairs).
    let dir = tmp("ste");
    // Steel at the rig's 30 N m, C_c at 70 N m (full-ring body, the +-1 neighbours' rim
    // coupling in the file and used by the STE): -22.8 % with the rig's flank errors (4/3 um
    // slope, 2 um fullness: comparable with the ~2 um mean deflection, so double contact is
    // partly lost; ISO's own allowance for that, the low-load factor 0.713 at 25.9 N/mm, would
    // make it +8.2 %), -10.2 % with ideal flanks (+3.1 % with the pairs independent).
    let (rs, run_s) = steel_run();
    let ps = dir.join("steel.json");
    // The file carries the coupling.
    assert!(run_s
        .file
        .neighbour_body_compliance_m_per_n
        .as_ref()
        .is_some_and(|m| m.contains_key("+1") && m.contains_key("-1")));
    run_s.file.write(&ps).unwrap();
    let (back, warnings) = ToothComplianceFile::read(&ps).unwrap();
    assert!(
        warnings.iter().all(|w| w.contains("not symmetric")),
        "{warnings:?}"
    );
    assert_eq!(back.points.len(), 35);
    assert_eq!(back.contact.method, "fe-gap");
    // Provenance: deck / elements / dofs are the 3D body model's, the contact table's own
    // models are counted separately (elements of the 5 tooth-pair models, SOL 106 solves).
    assert_eq!(back.provenance.elements, run_s.body.stats.elements as u64);
    assert_eq!(
        back.provenance.contact_elements,
        Some(run_s.contact.stats.elements as u64)
    );
    assert!(back.provenance.contact_solves.unwrap_or(0) >= 35);
    let iso_s = iso_mesh_stiffness(&rs.geometry, &rs.pinion_material, &rs.gear_material);
    let ks_err = ste_mean_stiffness(rs, &ps, rs.torque_nm(), true) / iso_s;
    let ks_ideal = ste_mean_stiffness(rs, &ps, rs.torque_nm(), false) / iso_s;
    let ks_ind = ste_mean_stiffness_with(rs, &ps, rs.torque_nm(), false, true) / iso_s;
    eprintln!(
        "steel / ISO: errors {ks_err:.4}, ideal {ks_ideal:.4}, ideal independent pairs {ks_ind:.4}"
    );
    // The rim coupling against its estimate from the same FE matrices by a separate
    // implementation, tools/rim_coupling_estimate.py (uniform face, ideal flanks, run on the
    // summary JSON of `gearfe compliance decks/rigs/thesis-steel-32-32.toml` with contact
    // ratio 1.668): coupled / independent 0.874 (the STE: 0.871).
    assert!(
        (ks_ideal / ks_ind / 0.874 - 1.0).abs() < 0.03,
        "coupled / independent {:.4}",
        ks_ideal / ks_ind
    );
    assert!((ks_err - 1.0).abs() < 0.25, "steel {ks_err:.4}");
    assert!((ks_ideal - 1.0).abs() < 0.25, "steel ideal {ks_ideal:.4}");

    // Nylon at the rig's 40 N m, C_c at 70 N m: +2.9 % (the Done-when item; +21.1 % with the
    // pairs independent). Above steel's -10.2 % (ideal) because ISO scales c' linearly with
    // E, which is exact only between
    // elastically similar states (same w / E' and nu), and the Hertz part is not: a ~ sqrt(w R
    // / E*), so at the same torque nylon's E'-normalised flattening ln(2 h / a) is about half
    // of steel's, and nu 0.35 vs 0.3 adds 3.7 % to E'. Like with like: the nylon pair at the
    // similar load (torques x E'_nylon / E'_steel = 0.01575, i.e. C_c at 1.10 N m, STE at
    // 0.47 N m, same flank errors in um) must then match ISO as steel does.
    let rn = rig("thesis-nylon-32-32.toml");
    let mn = &rn.pinion_material;
    let run_n = pinion_run(&rn);
    assert_eq!(run_n.file.material.youngs_modulus_pa, mn.youngs_modulus_pa);
    assert_eq!(run_n.file.material.poisson_ratio, mn.poisson_ratio);
    let pn = dir.join("nylon.json");
    run_n.file.write(&pn).unwrap();
    let iso_n = iso_mesh_stiffness(&rn.geometry, mn, &rn.gear_material);
    let kn_op = ste_mean_stiffness(&rn, &pn, rn.torque_nm(), true) / iso_n;
    let k = plane_modulus(mn) / plane_modulus(&rs.pinion_material);
    let w_sim = fe::design_line_load(&rn.geometry, DESIGN_TORQUE_NM * k);
    let psim = dir.join("nylon-similar.json");
    let run_sim = with_contact_at(&rn, &run_n, w_sim, "nylon-similar-load", &psim);
    let t_sim = rs.torque_nm() * k;
    let kn_err = ste_mean_stiffness(&rn, &psim, t_sim, true) / iso_n;
    let kn_ideal = ste_mean_stiffness(&rn, &psim, t_sim, false) / iso_n;
    eprintln!(
        "nylon / ISO: operating {kn_op:.4}; similar load: errors {kn_err:.4}, ideal {kn_ideal:.4}"
    );
    assert!(
        (kn_op - 1.0).abs() < 0.25,
        "nylon at the rig's 40 N m {kn_op:.4}"
    );
    // Similar load: within 25 % of ISO, and within 4 % of steel's ratios (the 3D body is not
    // plane strain, so nu 0.35 vs 0.3 leaves ~2 %).
    assert!(
        (kn_err - 1.0).abs() < 0.25,
        "nylon, similar load {kn_err:.4}"
    );
    assert!(
        (kn_ideal - 1.0).abs() < 0.25,
        "nylon ideal, similar load {kn_ideal:.4}"
    );
    assert!(
        (kn_err / ks_err - 1.0).abs() < 0.04,
        "{kn_err:.4} vs steel {ks_err:.4}"
    );
    assert!(
        (kn_ideal / ks_ideal - 1.0).abs() < 0.04,
        "{kn_ideal:.4} vs {ks_ideal:.4}"
    );
    // Operating load: the stiffening over the similar load is the Hertz term's. Predicted at
    // the pitch point with Weber's flattening (1949, gear-domain.md 2.3(c)) on the FE body:
    // (q_B + c_Weber(w_sim)) / (q_B + c_Weber(w_70)) = 1.18 for a single pair; the STE's mean
    // ratio (1.14: the coupled pairs share the body part, which dilutes the contact term;
    // the errors are negligible against nylon's ~0.1 mm deflection) within 5 %.
    let s_op = fe::pitch_summary(&rn, &run_n);
    let s_sim = fe::pitch_summary(&rn, &run_sim);
    let predicted = (s_sim.fe_body_m2_per_n + s_sim.weber_contact_m2_per_n)
        / (s_op.fe_body_m2_per_n + s_op.weber_contact_m2_per_n);
    let measured = kn_op / ste_mean_stiffness(&rn, &psim, t_sim, false) * iso_n;
    eprintln!("nylon operating / similar load: STE {measured:.4}, Weber-predicted {predicted:.4}");
    assert!(
        (measured / predicted - 1.0).abs() < 0.05,
        "{measured:.4} vs {predicted:.4}"
    );
    // Mirror: the STEEL pair in nylon's operating state (all torques / k: C_c at 4444 N m,
    // STE at 2540 N m, line load 2335 N/mm, Hertz p0 3.1 GPa) reads as far above ISO as nylon
    // does (the rest is nu). A consistency check of elastic similarity (true by construction
    // in a linear-elastic model, so it checks the pipeline's scaling: separate FE runs, files,
    // STE), showing that nylon's excess over steel comes with the state w / E', which
    // E-scaled ISO's constant c' ignores.
    let w_mirror = fe::design_line_load(&rs.geometry, DESIGN_TORQUE_NM / k);
    let pm = dir.join("steel-at-nylon-state.json");
    with_contact_at(rs, run_s, w_mirror, "steel-at-nylon-state", &pm);
    let ks_m = ste_mean_stiffness(rs, &pm, rn.torque_nm() / k, true) / iso_s;
    eprintln!("steel at nylon's 40 N m state / ISO: {ks_m:.4} (nylon {kn_op:.4})");
    assert!((ks_m / kn_op - 1.0).abs() < 0.04, "{ks_m:.4} vs {kn_op:.4}");
    // Plane-strain scaling of the body part: E' C_B equal for steel and nylon (the 3D model
    // is not exactly plane strain, so a small Poisson effect remains).
    let bs = run_s.body.line_load_compliance(2) * plane_modulus(&rs.pinion_material);
    let bn = run_n.body.line_load_compliance(2) * plane_modulus(mn);
    assert!((bn / bs - 1.0).abs() < 0.05, "{bs} {bn}");
}

#[test]
fn body_compliance_of_a_rim_sector_converges_to_the_full_ring() {
    // The rim model: a sector of plain rim with roller cut faces (no circumferential motion)
    // holds the rim back, so the body compliance grows with the sector and only converges as
    // the sector closes into the ring (measured, pitch-point line load, refine 1: +-7 pi/z
    // -14.8 %, +-17 pi/z -2.0 %, +-25 pi/z -0.4 % below the closed ring, 2.5865e-11 m^2/N).
    // The default is the ring (no cut faces, no BC choice). Compliance ordering is the check:
    // a roller sector is the ring with extra constraints, so it can only be stiffer.
    let r = rig("thesis-steel-32-32.toml");
    let body = |extra: f64| {
        let spec = FeSpec {
            rim_extra_pitches: extra,
            neighbour_teeth: 0,
            ..FeSpec::default()
        };
        pinion_body(&r, &spec).line_load_compliance(2)
    };
    let ring = body(f64::INFINITY);
    let (s3, s8, s12) = (body(3.0), body(8.0), body(12.0));
    eprintln!(
        "rim sector / ring: 3 {:.4}, 8 {:.4}, 12 {:.4}",
        s3 / ring,
        s8 / ring,
        s12 / ring
    );
    assert!(s3 < s8 && s8 < s12 && s12 < ring);
    assert!(s3 / ring < 0.90, "3 pitches {:.4}", s3 / ring);
    assert!(
        (s12 / ring - 1.0).abs() < 0.01,
        "12 pitches {:.4}",
        s12 / ring
    );
}

#[test]
fn neighbour_teeth_stiffen_the_rim_and_share_its_rotation() {
    // With the unloaded neighbours meshed (one each side), the loaded tooth's own body
    // compliance drops a little (the neighbours' roots stiffen the rim: measured -1.7 % at the
    // pitch point; -2.0 / -2.1 % with 2 / 3 each side), and the neighbours move with the rim:
    // under a pitch-point line load, 33 % of the loaded tooth's own body deflection (25 % at
    // +-2 pitches, 20 % at +-3), almost the same at every profile position of the neighbour
    // (within 7 % for this load; 16-18 % for a tip load), i.e. a rotation of the
    // rim about the bore rather than a bending of the neighbour. Reciprocity (Maxwell-Betti,
    // with B not A so only near) and the rotational symmetry of the ring give
    // C(+1)[i][j] ~ C(-1)[j][i].
    let r = rig("thesis-steel-32-32.toml");
    let body = |nb: usize| {
        let spec = FeSpec {
            neighbour_teeth: nb,
            ..FeSpec::default()
        };
        pinion_body(&r, &spec)
    };
    let (b0, b1) = (body(0), body(1));
    assert!(b0.cross.is_empty());
    let own0 = b0.line_load_compliance(2);
    let own = b1.line_load_compliance(2);
    eprintln!("own body with / without neighbours {:.4}", own / own0);
    assert!(own < own0 && own / own0 > 0.95);
    let np = b1.deck.n_profile;
    for off in [-1, 1] {
        let c = b1.cross_line_load(off, 2, 2).unwrap();
        eprintln!("neighbour {off:+}: {:.4} of the own deflection", c / own);
        assert!(c / own > 0.25 && c / own < 0.40, "{off}: {:.4}", c / own);
        // Flat over the neighbour's profile: a rim rotation, not a bending.
        let row: Vec<f64> = (0..np)
            .map(|a| b1.cross_line_load(off, a, 2).unwrap())
            .collect();
        let (lo, hi) = row
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
        assert!(hi / lo < 1.15, "{row:?}");
    }
    for i in 0..np {
        for j in 0..np {
            let (p, m) = (
                b1.cross_line_load(1, i, j).unwrap(),
                b1.cross_line_load(-1, j, i).unwrap(),
            );
            assert!((p / m - 1.0).abs() < 0.05, "{i} {j}: {p:.4e} {m:.4e}");
        }
    }
}

#[test]
fn rim_coupled_pairs_two_springs_closed_form() {
    // A file with one face point, a body compliance c_b and contact c_c the same everywhere and
    // a rim coupling x to both neighbours: with ideal flanks each position in single contact
    // has stiffness 1 / C (C = 2 c_b + 2 c_c / b, both wheels), each in double contact the
    // two-spring system [[C, 2x], [2x, C]]: 1^T M^-1 1 = 2 / (C + 2x) (closed form); with
    // `independent_pairs` 2 / C.
    let r = rig("thesis-steel-32-32.toml");
    let (cb, cc, x) = (1.0e-9, 2.0e-11, 0.3e-9);
    let b = r.geometry.face_width_m;
    let rb = r.geometry.pinion.base_radius_m;
    let radii = [0.0465, 0.0525];
    let roll = |rr: f64| ((rr * rr - rb * rb).sqrt() / rb).to_degrees();
    let doc = serde_json::json!({
        "format": "tooth-compliance/1",
        "gear": {"teeth": 32, "module_m": 3.0788e-3, "pressure_angle_deg": 20.0,
                 "face_width_m": b, "addendum_coeff": 1.0, "dedendum_coeff": 1.25,
                 "profile_shift_coeff": 0.0},
        "material": {"youngs_modulus_pa": r.pinion_material.youngs_modulus_pa,
                     "poisson_ratio": r.pinion_material.poisson_ratio},
        "points": [
            {"id": 1, "roll_angle_deg": roll(radii[0]), "radius_m": radii[0], "face_position_m": 0.5 * b},
            {"id": 2, "roll_angle_deg": roll(radii[1]), "radius_m": radii[1], "face_position_m": 0.5 * b}
        ],
        "body_compliance_m_per_n": [[cb, cb], [cb, cb]],
        "neighbour_body_compliance_m_per_n": {"+1": [[x, x], [x, x]], "-1": [[x, x], [x, x]]},
        "contact": {"roll_angle_deg": [roll(radii[0]), roll(radii[1])], "line_load_n_per_m": 6.4e4,
                    "compliance_m_per_n": [cc, cc], "method": "test-constant"},
        "provenance": {"engine": "test", "version": "0", "deck": "-", "mesh": "-",
                       "elements": 0, "dofs": 0, "created_utc": "2026-12-13T00:00:00Z"}
    });
    let dir = tmp("coupled-closed-form");
    let path = dir.join("c.json");
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    let rf = fe::rig_with_files(&r, &path, &path).unwrap();
    let c = 2.0 * cb + 2.0 * cc / b;
    let (k1, k2, k2_ind) = (1.0 / c, 2.0 / (c + 2.0 * x), 2.0 / c);
    for (independent, k_double) in [(false, k2), (true, k2_ind)] {
        let opts = SteOptions {
            independent_pairs: independent,
            ..SteOptions::default()
        };
        let model = SteModel::new(&rf, &opts).unwrap();
        assert_eq!(model.face_slices, 1);
        assert_eq!(model.rim_coupling, !independent);
        let res = model
            .evaluate(rf.torque_nm(), &[], &EvalOptions::default())
            .unwrap();
        let scale = rf.file.compliance.stiffness_scale;
        let (mut n1, mut n2) = (0, 0);
        for (k, &np) in res.k_tangent_n_per_m.iter().zip(&res.pair_count) {
            let want = if np == 1 { k1 } else { k_double } * scale;
            assert!((k / want - 1.0).abs() < 1e-9, "{np} pairs: {k} vs {want}");
            if np == 1 {
                n1 += 1;
            } else {
                n2 += 1;
            }
        }
        assert!(n1 > 0 && n2 > 0, "{n1} {n2}");
    }
}

/// A one-face-point tooth-compliance/1 document: body `cb`, contact `cc` everywhere, grid radii
/// `radii`, optional neighbour matrices (2 x 2 over the radii).
fn constant_file(
    r: &Rig,
    radii: [f64; 2],
    cb: f64,
    cc: f64,
    neighbours: Option<serde_json::Value>,
) -> serde_json::Value {
    let b = r.geometry.face_width_m;
    let rb = r.geometry.pinion.base_radius_m;
    let roll = |rr: f64| ((rr * rr - rb * rb).sqrt() / rb).to_degrees();
    let mut doc = serde_json::json!({
        "format": "tooth-compliance/1",
        "gear": {"teeth": 32, "module_m": 3.0788e-3, "pressure_angle_deg": 20.0,
                 "face_width_m": b, "addendum_coeff": 1.0, "dedendum_coeff": 1.25,
                 "profile_shift_coeff": 0.0},
        "material": {"youngs_modulus_pa": r.pinion_material.youngs_modulus_pa,
                     "poisson_ratio": r.pinion_material.poisson_ratio},
        "points": [
            {"id": 1, "roll_angle_deg": roll(radii[0]), "radius_m": radii[0], "face_position_m": 0.5 * b},
            {"id": 2, "roll_angle_deg": roll(radii[1]), "radius_m": radii[1], "face_position_m": 0.5 * b}
        ],
        "body_compliance_m_per_n": [[cb, cb], [cb, cb]],
        "contact": {"roll_angle_deg": [roll(radii[0]), roll(radii[1])], "line_load_n_per_m": 6.4e4,
                    "compliance_m_per_n": [cc, cc], "method": "test-constant"},
        "provenance": {"engine": "test", "version": "0", "deck": "-", "mesh": "-",
                       "elements": 0, "dofs": 0, "created_utc": "2026-12-13T00:00:00Z"}
    });
    if let Some(nb) = neighbours {
        doc["neighbour_body_compliance_m_per_n"] = nb;
    }
    doc
}

/// Only `wheel` couples, through its `key` matrix with the single entry X at (response grid
/// index, load grid index) `entry`, the other offset zero; both wheels' grids span their path
/// radii, low to high. In double contact at position i (pairs at m = i and the older at
/// m + npm) the coupling is X w(entry.0, f_old) w(entry.1, f_new) / 2 (bilinear weights on the
/// coupled wheel's grid, symmetrised with a zero transpose) and the stiffness 2 / (C + s);
/// single contact 1 / C (closed form), to 1e-9 at every position.
fn check_one_sided_coupling(wheel: Wheel, key: &str, entry: (usize, usize)) {
    let r = rig("thesis-steel-32-32.toml");
    let g = &r.geometry;
    let (cb, cc, xx) = (1.0e-9, 2.0e-11, 1.0e-9);
    let model0 = SteModel::new(&r, &SteOptions::default()).unwrap();
    let (ds, m_max, npm) = (model0.ds_m, model0.m_max, model0.positions_per_mesh);
    let rad = |w: Wheel, m: usize| g.radius_at(w, g.s_start_m + m as f64 * ds);
    let grid = |w: Wheel| {
        let (a, b) = (rad(w, 0), rad(w, m_max));
        [a.min(b), a.max(b)]
    };
    let mut m = [[0.0; 2]; 2];
    m[entry.0][entry.1] = xx;
    let other = if key == "+1" { "-1" } else { "+1" };
    let nb = serde_json::json!({ key: m, other: [[0.0, 0.0], [0.0, 0.0]] });
    let dir = tmp(&format!("coupling-orientation-{}", wheel.as_str()));
    let mut paths = Vec::new();
    for w in [Wheel::Pinion, Wheel::Gear] {
        let doc = constant_file(&r, grid(w), cb, cc, (w == wheel).then(|| nb.clone()));
        let p = dir.join(format!("{}.json", w.as_str()));
        std::fs::write(&p, serde_json::to_string(&doc).unwrap()).unwrap();
        paths.push(p);
    }
    let rf = fe::rig_with_files(&r, &paths[0], &paths[1]).unwrap();
    let model = SteModel::new(&rf, &SteOptions::default()).unwrap();
    assert!(model.rim_coupling);
    let only = format!("only the {}", wheel.as_str());
    assert!(
        model.warnings.iter().any(|w| w.contains(&only)),
        "{:?}",
        model.warnings
    );
    let res = model
        .evaluate(rf.torque_nm(), &[], &EvalOptions::default())
        .unwrap();
    let c = 2.0 * cb + 2.0 * cc / g.face_width_m;
    let scale = rf.file.compliance.stiffness_scale;
    let [lo, hi] = grid(wheel);
    let weight = |index: usize, m: usize| {
        let f = (rad(wheel, m) - lo) / (hi - lo);
        if index == 0 {
            1.0 - f
        } else {
            f
        }
    };
    let mut n2 = 0;
    for i in 0..npm {
        let k = res.k_tangent_n_per_m[i];
        let want = if i + npm <= m_max {
            n2 += 1;
            let sc = 0.5 * xx * weight(entry.0, i + npm) * weight(entry.1, i);
            2.0 / (c + sc)
        } else {
            1.0 / c
        } * scale;
        assert!((k / want - 1.0).abs() < 1e-9, "position {i}: {k} vs {want}");
    }
    assert!(n2 > npm / 2, "{n2}");
}

#[test]
fn rim_coupling_orientation_older_pair_is_the_pinions_plus_one_neighbour() {
    // Only the pinion couples: C(+1) = [[0, 0], [X, 0]] (a response at the high grid radius to
    // a load at the low one). The older pair (nearer the pinion tip) is the newer one's +1
    // neighbour, so s = X f_old (1 - f_new) / 2; swapping +1 and -1, older and newer, or
    // response and load gives X f_new (1 - f_old) / 2, ~18 x smaller (the stiffness 6-9 %).
    check_one_sided_coupling(Wheel::Pinion, "+1", (1, 0));
}

#[test]
fn rim_coupling_orientation_older_pair_is_the_gears_minus_one_neighbour() {
    // The gear's mirror: along the path the gear's radius falls, so the older pair's gear
    // tooth (nearer the gear root) is the newer one's -1 neighbour. C(-1) = [[0, X], [0, 0]]
    // (a response at the low radius to a load at the high one): s = X (1 - g_old) g_new / 2;
    // a swap gives X (1 - g_new) g_old / 2.
    check_one_sided_coupling(Wheel::Gear, "-1", (0, 1));
}

#[test]
fn rim_coupling_of_zero_changes_nothing_with_nonlinear_contact() {
    // The coupled solve (all pairs as one block) with zero coupling matrices must give the
    // independent solve's answer: here with the FE file's nonlinear contact table (Hertz
    // deflection vs load), i.e. the secant fixed point and the tangent stiffness of the
    // coupled path, against the block path, to round-off.
    let (rs, run_s) = steel_run();
    let mut file = run_s.file.clone();
    for m in file
        .neighbour_body_compliance_m_per_n
        .iter_mut()
        .flat_map(|m| m.values_mut())
    {
        m.iter_mut()
            .for_each(|row| row.iter_mut().for_each(|v| *v = 0.0));
    }
    let dir = tmp("coupling-zero");
    let p = dir.join("zero.json");
    file.write(&p).unwrap();
    let mut f = fe::rig_with_files(rs, &p, &p).unwrap().file;
    f.compliance.contact = gearfe::gear::rig::ContactLaw::Nonlinear;
    let rf = Rig::from_file(f, "", rs.path.as_deref()).unwrap();
    let run = |independent_pairs: bool| {
        let opts = SteOptions {
            independent_pairs,
            ..SteOptions::default()
        };
        let model = SteModel::new(&rf, &opts).unwrap();
        assert!(!model.linear);
        assert_eq!(model.rim_coupling, !independent_pairs);
        model
            .evaluate(rf.torque_nm(), &rf.all_effects(), &EvalOptions::default())
            .unwrap()
    };
    let (a, b) = (run(false), run(true));
    let (ka, kb) = (a.mean_stiffness(), b.mean_stiffness());
    assert!((ka / kb - 1.0).abs() < 1e-8, "{ka} {kb}");
    let worst = a
        .approach_m
        .iter()
        .zip(&b.approach_m)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let scale = b.approach_m.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(worst < 1e-8 * scale, "{worst} vs {scale}");
}

#[test]
#[ignore = "refinement study (~2 min release, 6.4 GB: refine 3 has 406k dofs); table in docs/VERIFICATION.md"]
fn c_b_converges_to_1pct_under_refinement() {
    // Fig. 3.3 analogue, measured with `gearfe compliance --convergence 3` (same code path,
    // full-ring rim): refine 1 (10 052 elements) -> 2 (48 160) -> 3 (130 452): pitch-point
    // line-load body compliance 2.5865e-11 -> 2.6336e-11 -> 2.6435e-11 m^2/N (+1.8 %,
    // +0.38 %), mid-face diagonal +0.27 %, +0.07 %, mean |C_B| +1.9 %, +0.35 %. Asserted:
    // refine 2 -> 3 below 1 %.
    let r = rig("thesis-steel-32-32.toml");
    let rows = fe::convergence(&r, Wheel::Pinion, &FeSpec::default(), &[1, 2, 3], &|_| {}).unwrap();
    for row in &rows {
        eprintln!("{row:?}");
    }
    let (a, b) = (&rows[1], &rows[2]);
    assert!((a.c_diag_pitch_mid / b.c_diag_pitch_mid - 1.0).abs() < 0.01);
    assert!((a.q_line_pitch / b.q_line_pitch - 1.0).abs() < 0.01);
    assert!((a.c_mean / b.c_mean - 1.0).abs() < 0.01);
}

#[test]
fn generated_decks_are_plain_small_field_and_parse() {
    // pyNastran-readable: small-field GRID / CHEXA / CPENTA only in the mesh file, no
    // large-field (`*`) cards anywhere.
    let (_, run) = steel_run();
    let mesh = &run.body.deck.mesh_text;
    for l in mesh.lines().filter(|l| !l.starts_with('$')) {
        let card = l.split_whitespace().next().unwrap_or("");
        assert!(
            ["GRID", "CHEXA", "CPENTA"].contains(&card) || l.starts_with('+'),
            "{l}"
        );
        assert!(l.len() <= 80 && !card.ends_with('*'), "{l}");
    }
    assert!(run.body.deck.penta > 0 && run.body.deck.hexa > 0);
    assert!(!run.body.deck.text.contains('*'));
    assert!(!run.contact.sample_deck.contains('*'));
    // The deck is what was solved: it builds again with 35 subcases.
    let read = gearfe::deck::read_deck_str("body.bdf", &run.body.deck.text);
    assert!(!read.diagnostics.has_errors());
    let (m, d) = gearfe::model::build::build_model(&read.deck);
    assert!(!d.has_errors());
    assert_eq!(m.unwrap().subcases.len(), 35);
}

fn thesis_wheel() -> WheelGeometry {
    PairGeometry::new(
        &GearData::standard(32, 3.0788e-3, 0.0235),
        &GearData::standard(32, 3.0788e-3, 0.0235),
        None,
    )
    .unwrap()
    .pinion
}

#[test]
fn rack_generated_fillet_meets_the_involute() {
    // The last trochoid sample is generated by the rack round's tangent point with the
    // straight rack flank, which also generates the involute there: the half tooth angle of
    // the fillet equals the involute's psi(r) = pi/(2z) + 2x tan(a)/z + inv(a) - inv(a_r).
    let w = thesis_wheel();
    let p = ToothProfile::new(&w, DEFAULT_RACK_TIP_RADIUS_COEFF).unwrap();
    let (r, psi) = p.fillet_half_angle_samples();
    let rl = *r.last().unwrap();
    let pl = *psi.last().unwrap();
    assert!(
        (pl - w.half_tooth_angle(rl)).abs() < 1e-9,
        "{pl} vs {}",
        w.half_tooth_angle(rl)
    );
    assert!(p.form_radius_m > w.base_radius_m && p.form_radius_m < w.pitch_radius_m);
    assert!((r[0] - w.root_radius_m).abs() < 1e-9);
    // Root land: the fillet leaves the root circle inside half the pitch angle.
    assert!(p.root_fillet_half_angle_rad < PI / 32.0);
}

#[test]
fn load_normal_is_tangent_to_the_base_circle() {
    let w = thesis_wheel();
    let p = ToothProfile::new(&w, 0.38).unwrap();
    let rr = w.pitch_radius_m;
    let n = p.load_normal(rr);
    let q = p.flank_point(rr);
    // Line of action: the normal line's distance from the centre is r_b.
    let d = (q[0] * n[1] - q[1] * n[0]).abs();
    assert!((d - w.base_radius_m).abs() < 1e-9);
    assert!(n[0] < 0.0);
    let yb = p.centre_point_y(rr);
    assert!(yb > w.root_radius_m && yb < rr);
}

#[test]
fn section_mesh_area_equals_tooth_plus_rim_sector() {
    // Area of the section mesh vs the integral of 2 psi(R) R dR over the tooth plus the rim
    // sector, the side blocks or the full annulus (closed forms), to 0.5 %.
    let w = thesis_wheel();
    let p = ToothProfile::new(&w, 0.38).unwrap();
    let spec = SectionSpec {
        across: 8,
        tooth_rows: 14,
        rim_first_step_m: None,
        rim_ratio: 1.3,
        rim_extra_pitches: 0.0,
        neighbour_teeth: 0,
        rim_depth_m: 3.0 * w.module_m,
        key_radii_m: vec![w.pitch_radius_m],
        focus: None,
    };
    let s = Section::build(&p, &spec).unwrap();
    assert!(s.flank_node(w.pitch_radius_m).is_some());
    let (rf, ra) = (w.root_radius_m, w.tip_radius_m);
    let rim = PI / 32.0 * (rf * rf - (rf - spec.rim_depth_m).powi(2));
    let n = 4000;
    let tooth: f64 = (0..n)
        .map(|k| {
            let rr = rf + (ra - rf) * (k as f64 + 0.5) / n as f64;
            2.0 * p.half_angle(rr) * rr * (ra - rf) / n as f64
        })
        .sum();
    let a = s.area();
    assert!(
        ((a - rim - tooth) / (rim + tooth)).abs() < 5e-3,
        "{a} {rim} {tooth}"
    );
    assert!(!s.tris.is_empty());
    // Side blocks add exactly 2 extra pitch sectors of rim (one pitch each side).
    let wide = Section::build(
        &p,
        &SectionSpec {
            rim_extra_pitches: 1.0,
            ..spec.clone()
        },
    )
    .unwrap();
    let extra = 2.0 * 2.0 * PI / 32.0 * 0.5 * (rf * rf - (rf - spec.rim_depth_m).powi(2));
    assert!(((wide.area() - a - extra) / extra).abs() < 5e-3);
    // The full ring: tooth + the whole annulus, no cut faces, and the two sides closed at the
    // back of the gear (no two nodes at the same place, every node in an element).
    let ring = Section::build(
        &p,
        &SectionSpec {
            rim_extra_pitches: f64::INFINITY,
            ..spec.clone()
        },
    )
    .unwrap();
    // Far from the tooth the rim columns grow to about one pitch (the blended last one ~1.4),
    // whose chords cut the circle: the polygon lacks theta^2 / 6 = 0.6-1.2 % of those columns'
    // area (measured -0.56 % in all).
    let annulus = PI * (rf * rf - (rf - spec.rim_depth_m).powi(2));
    assert!(
        ((ring.area() - annulus - tooth) / (annulus + tooth)).abs() < 1e-2,
        "{} {annulus} {tooth}",
        ring.area()
    );
    assert!(ring.cut.is_empty());
    let mut keys: Vec<(i64, i64)> = ring
        .nodes
        .iter()
        .map(|q| ((q[0] * 1e9).round() as i64, (q[1] * 1e9).round() as i64))
        .collect();
    keys.sort_unstable();
    let n_nodes = keys.len();
    keys.dedup();
    assert_eq!(
        keys.len(),
        n_nodes,
        "coincident nodes: the ring is not closed"
    );
    let mut used = vec![false; n_nodes];
    for q in &ring.quads {
        q.iter().for_each(|&k| used[k] = true);
    }
    for t in &ring.tris {
        t.iter().for_each(|&k| used[k] = true);
    }
    assert!(used.iter().all(|&u| u));
    // Two neighbour teeth each side: the same ring plus four more teeth, still closed.
    let nb = Section::build(
        &p,
        &SectionSpec {
            rim_extra_pitches: f64::INFINITY,
            neighbour_teeth: 2,
            ..spec.clone()
        },
    )
    .unwrap();
    assert_eq!(nb.neighbours.len(), 4);
    let a_nb = nb.area();
    assert!(
        ((a_nb - annulus - 5.0 * tooth) / (annulus + 5.0 * tooth)).abs() < 1e-2,
        "{a_nb}"
    );
    let mut keys: Vec<(i64, i64)> = nb
        .nodes
        .iter()
        .map(|q| ((q[0] * 1e9).round() as i64, (q[1] * 1e9).round() as i64))
        .collect();
    keys.sort_unstable();
    let n_nodes = keys.len();
    keys.dedup();
    assert_eq!(keys.len(), n_nodes, "coincident nodes between the copies");
    // Copies must leave plain rim to close the ring: 2 n + 1 < z.
    let too_many = Section::build(
        &p,
        &SectionSpec {
            rim_extra_pitches: f64::INFINITY,
            neighbour_teeth: 16,
            ..spec.clone()
        },
    );
    assert!(too_many.is_err_and(|e| e.contains("at most 15")));
    // A copy's flank node sits where the tooth's rotated by its pitch offset does.
    let (off, map) = &nb.neighbours[1];
    let fl = nb.flank[3].1;
    let d = *off as f64 * 2.0 * PI / 32.0;
    let (q0, q1) = (nb.nodes[fl], nb.nodes[map[fl]]);
    assert!((q1[0] - (q0[0] * d.cos() + q0[1] * d.sin())).abs() < 1e-12);
    assert!((q1[1] - (q0[1] * d.cos() - q0[0] * d.sin())).abs() < 1e-12);
    let f = Section::build(
        &p,
        &SectionSpec {
            focus: Some((w.pitch_radius_m, 2e-5)),
            ..spec
        },
    )
    .unwrap();
    assert!(f.nodes.len() > s.nodes.len());
}

#[test]
fn hertz_pressure_nodal_forces_sum_to_the_line_load() {
    let t: Vec<f64> = (-20..=20).map(|k| k as f64 * 0.01).collect();
    let f = fe::hertz_nodal(&t, 0.1, 50.0);
    let s: f64 = f.iter().sum();
    assert!((s - 50.0).abs() < 1e-9);
    assert!((f[10] - f[30]).abs() < 1e-9 * s);
    assert!(f[20] >= f[19]);
    assert_eq!(f[0], 0.0);
}

#[test]
fn coy_chao_element_size_reproduces_the_gap_contact_c_c() {
    // Coy & Chao (1982; thesis eq. 3.13): an element size e = b (1.2 - 0.2 c/e) at the
    // contact (here c/e = 1 and b the semi-width: e = a at the design load, ~10x coarser than
    // the default a_min / 3) is enough for the contact *deformation*. The tooth-pair C_c on
    // that mesh is within 2 % of the default at all 5 positions (measured -0.1, +0.9, -0.7,
    // +0.4, +0.2 %; with the printed b = 2a +0.1 .. -1.7 %; halving the default size changes
    // it by < 0.4 %, docs/COMPLIANCE.md).
    let (r, run) = steel_run();
    let g = &r.geometry;
    let w = fe::design_line_load(g, DESIGN_TORQUE_NM);
    let c = fe::contact_compliance_gap(
        g,
        Wheel::Pinion,
        &r.pinion_material,
        &r.gear_material,
        &FeSpec::default(),
        &fe::PairContactSpec {
            size_over_a_min: None,
            ..Default::default()
        },
        5,
        w,
        "coy-chao",
        &|_| {},
    )
    .unwrap();
    for k in 0..5 {
        let b = c.half_width_m[k];
        assert!((c.element_size_m[k] / b - 1.0).abs() < 1e-12);
        let q = c.compliance_m2_per_n[k] / run.contact.compliance_m2_per_n[k];
        assert!(
            (q - 1.0).abs() < 0.02,
            "position {k}: Coy & Chao / default {q:.4}"
        );
    }
}
