//! Normal modes (SOL 103) verification: closed forms (spring-mass chain, Euler-Bernoulli
//! beams, Kirchhoff plate), peer golden files (MYSTRAN, NASTRAN-95, CalculiX numbers in
//! tests/golden/peer/modes_103.json, decks copied unchanged from the peer suite into
//! tests/golden/peer/decks/), Sturm-sequence checks (repeated roots, ranges), rigid-body
//! modes of free-free models, residuals, and the JSON / CSV / VTK outputs.

use gearfe::cli::run::{run_deck, write_outputs, Formats, RunOutput};
use gearfe::solvers::modes::{self, ModeRequest};
use serde_json::Value;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const E: f64 = 2.1e11;
const RHO: f64 = 7850.0;

fn run(path: &Path) -> RunOutput {
    match run_deck(path) {
        Ok(o) => o,
        Err(f) => panic!("{} failed:\n{}", path.display(), f.render()),
    }
}

fn peer_deck(name: &str) -> PathBuf {
    Path::new("tests/golden/peer/decks").join(format!("{name}.bdf"))
}

fn golden() -> Value {
    let s = std::fs::read_to_string("tests/golden/peer/modes_103.json").unwrap();
    serde_json::from_str(&s).unwrap()
}

fn golden_freqs(deck: &str, who: &str) -> Vec<f64> {
    golden()["decks"][deck][who]
        .as_array()
        .unwrap_or_else(|| panic!("no {who} numbers for {deck}"))
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

fn freqs(o: &RunOutput) -> Vec<f64> {
    o.results.subcases[0]
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Every modal run: Sturm check passed and every residual below 1e-8.
fn assert_sound(o: &RunOutput) {
    for sc in &o.results.subcases {
        let st = sc.sturm.as_ref().expect("Sturm row");
        assert_eq!(
            st.count_below_upper, st.found,
            "Sturm check: {} below {}, {} found",
            st.count_below_upper, st.shift, st.found
        );
        for m in &sc.modes {
            assert!(
                m.residual < 1e-8,
                "mode {} residual {:e}",
                m.mode,
                m.residual
            );
        }
    }
}

/// A deck written to a per-test temp file.
fn temp_deck(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gearfe_modes_tests_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{name}.bdf"));
    std::fs::write(&p, text).unwrap();
    p
}

/// A peer deck with some lines replaced (prefix match) or appended before ENDDATA.
fn edited_peer_deck(name: &str, replace: &[(&str, &str)], add: &[&str]) -> PathBuf {
    let src = std::fs::read_to_string(peer_deck(name)).unwrap();
    let mut out = String::new();
    for line in src.lines() {
        let mut l = line.to_string();
        for (from, to) in replace {
            if line.starts_with(from) {
                l = to.to_string();
            }
        }
        if line.starts_with("ENDDATA") {
            for a in add {
                out.push_str(a);
                out.push('\n');
            }
        }
        out.push_str(&l);
        out.push('\n');
    }
    // A fresh file per call: tests run in parallel threads of one process.
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    temp_deck(&format!("{name}_edited_{n}"), &out)
}

// ---------------------------------------------------------------------------------------
// Spring-mass chain

/// Peer deck spring_chain_103: ground -k- m -k- m ... (10 masses), fixed-free chain.
/// Closed form omega_j = 2 sqrt(k/m) sin((2j-1) pi / (2(2n+1))) (e.g. Meirovitch, Elements
/// of Vibration Analysis, the fixed-free lumped chain). Exact to 1e-6 (relative; measured
/// ~1e-14).
#[test]
fn spring_chain_103_fixed_free_closed_form() {
    let o = run(&peer_deck("spring_chain_103"));
    assert_sound(&o);
    let f = freqs(&o);
    assert_eq!(f.len(), 5);
    let (k, m, n) = (1000.0f64, 2.0f64, 10.0f64);
    for (j, fj) in f.iter().enumerate() {
        let jj = j as f64 + 1.0;
        let w = 2.0 * (k / m).sqrt() * ((2.0 * jj - 1.0) * PI / (2.0 * (2.0 * n + 1.0))).sin();
        let exact = w / (2.0 * PI);
        assert!(rel(*fj, exact) < 1e-6, "mode {}: {fj} vs {exact}", j + 1);
    }
    // Peers (7 digits printed): MYSTRAN and NASTRAN-95 agree to their printed precision.
    for who in ["mystran", "n95-FEER"] {
        for (a, b) in f.iter().zip(golden_freqs("spring_chain_103", who)) {
            assert!(rel(*a, b) < 1e-6, "{who}: {a} vs {b}");
        }
    }
}

/// All 10 modes of the 10-DOF chain (the Krylov space is the whole space: the solver must end
/// the Lanczos run cleanly and still prove completeness by the Sturm count).
#[test]
fn spring_chain_all_modes_of_the_model() {
    let p = edited_peer_deck("spring_chain_103", &[("EIGRL", "EIGRL,10,,,10")], &[]);
    let o = run(&p);
    assert_sound(&o);
    let f = freqs(&o);
    assert_eq!(f.len(), 10);
    for (j, fj) in f.iter().enumerate() {
        let jj = j as f64 + 1.0;
        let w = 2.0 * (500.0f64).sqrt() * ((2.0 * jj - 1.0) * PI / 42.0).sin();
        assert!(rel(*fj, w / (2.0 * PI)) < 1e-9, "mode {}", j + 1);
    }
}

// ---------------------------------------------------------------------------------------
// Beams

/// Roots beta_n L of the Euler-Bernoulli cantilever and free-free beams (Blevins, Formulas
/// for Natural Frequency and Mode Shape, table 8-1).
const CANTILEVER_BL: [f64; 6] = [
    1.875_104_068_7,
    4.694_091_133_0,
    7.854_757_438_2,
    10.995_540_734_9,
    14.137_168_391_0,
    17.278_759_532_1,
];
const FREE_FREE_BL: [f64; 5] = [
    4.730_040_744_9,
    7.853_204_624_1,
    10.995_607_838_0,
    14.137_165_491_3,
    17.278_759_657_4,
];

fn eb_freq(bl: f64, l: f64, ei: f64, rho_a: f64) -> f64 {
    bl * bl / (2.0 * PI * l * l) * (ei / rho_a).sqrt()
}

/// CBAR beam deck along x: n elements, L = 1 m, A = 2e-4, I1 = 2e-9, I2 = 8e-9, J = 5e-9
/// (the peer cantilever's section), optional clamp at grid 1, consistent mass.
fn cbar_beam(n: usize, clamped: bool, nd: usize) -> String {
    let mut s = String::from("SOL 103\nCEND\nTITLE = cbar beam\n");
    if clamped {
        s.push_str("SPC = 1\n");
    }
    s.push_str("METHOD = 10\nBEGIN BULK\nPARAM,COUPMASS,1\n");
    s.push_str("MAT1,1,2.1E+11,,0.3,7850.\nPBAR,1,1,0.0002,2.E-9,8.E-9,5.E-9\n");
    for i in 0..=n {
        s.push_str(&format!(
            "GRID,{},,{:.12},0.,0.\n",
            i + 1,
            i as f64 / n as f64
        ));
    }
    for i in 0..n {
        s.push_str(&format!("CBAR,{},1,{},{},0.,1.,0.\n", i + 1, i + 1, i + 2));
    }
    if clamped {
        s.push_str("SPC1,1,123456,1\n");
    }
    s.push_str(&format!("EIGRL,10,,,{nd}\nENDDATA\n"));
    s
}

/// The first bending frequencies of both planes (I1 about the plane-1 bending, I2 the other),
/// sorted: the beam's lowest modes when torsion and axial are higher.
fn beam_bending(bl: &[f64], count: usize) -> Vec<f64> {
    let rho_a = RHO * 2e-4;
    let mut f: Vec<f64> = bl
        .iter()
        .flat_map(|b| {
            [
                eb_freq(*b, 1.0, E * 2e-9, rho_a),
                eb_freq(*b, 1.0, E * 8e-9, rho_a),
            ]
        })
        .collect();
    f.sort_by(f64::total_cmp);
    f.truncate(count);
    f
}

/// Euler-Bernoulli cantilever (Blevins table 8-1), 40 CBAR elements with consistent mass:
/// first 6 modes within 0.5 % (the bar); measured <= 0.0006 %, asserted 0.01 %.
#[test]
fn euler_bernoulli_cantilever_cbar_40_elements() {
    let o = run(&temp_deck("cantilever40", &cbar_beam(40, true, 6)));
    assert_sound(&o);
    let f = freqs(&o);
    let exact = beam_bending(&CANTILEVER_BL, 6);
    for (i, (a, b)) in f.iter().zip(&exact).enumerate() {
        assert!(rel(*a, *b) < 1e-4, "mode {}: {a} vs {b}", i + 1);
    }
}

/// Free-free Euler-Bernoulli beam (Blevins table 8-1), 40 CBAR elements, no constraints:
/// exactly 6 rigid-body modes (|f| < 2e-4 Hz measured, against 58.24 Hz for the first elastic
/// one), then the first 6 elastic modes within 0.5 % (the bar; asserted 0.01 %).
#[test]
fn euler_bernoulli_free_free_cbar_rigid_body_modes() {
    let o = run(&temp_deck("freefree40", &cbar_beam(40, false, 12)));
    assert_sound(&o);
    let f = freqs(&o);
    assert_eq!(f.len(), 12);
    let sc = &o.results.subcases[0];
    assert_eq!(sc.extra["rigid_body_modes"].as_u64(), Some(6));
    for (i, m) in sc.modes.iter().take(6).enumerate() {
        assert!(
            m.eigenvalue.abs() < 1e-6 * sc.modes[6].eigenvalue,
            "rigid mode {}: lambda {:e}",
            i + 1,
            m.eigenvalue
        );
    }
    let exact = beam_bending(&FREE_FREE_BL, 6);
    for (i, (a, b)) in f[6..].iter().zip(&exact).enumerate() {
        // Measured <= 0.0011 % (mode 6, 520.2646 vs 520.2590 Hz).
        assert!(rel(*a, *b) < 1e-4, "elastic mode {}: {a} vs {b}", i + 1);
    }
}

/// Peer deck cbar_cantilever_103 unchanged (20 elements, lumped mass): within 1 % of Euler-
/// Bernoulli, and equal to MYSTRAN / NASTRAN-95 (same lumped-mass beam) to 1e-5.
#[test]
fn cbar_cantilever_103_peer_deck() {
    for deck in ["cbar_cantilever_103", "cbar_cantilever_cord2r_103"] {
        let o = run(&peer_deck(deck));
        assert_sound(&o);
        let f = freqs(&o);
        assert_eq!(f.len(), 6);
        for (a, b) in f.iter().zip(golden_freqs(deck, "closed_form")) {
            assert!(rel(*a, b) < 1e-2, "{deck}: {a} vs closed form {b}");
        }
        for who in ["mystran", "n95-FEER"] {
            for (a, b) in f.iter().zip(golden_freqs(deck, who)) {
                assert!(rel(*a, b) < 1e-5, "{deck}: {a} vs {who} {b}");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Plates

/// Peer decks plate_cquad4_103 / plate_ctria3_103 unchanged: simply supported square plate,
/// 20 x 20 mesh, Kirchhoff f_mn = pi/2 ((m/a)^2 + (n/b)^2) sqrt(D / (rho t)) (Leissa, Vibration
/// of Plates, NASA SP-160): first 6 within 1 %. The (1,2)/(2,1) and (1,3)/(3,1) pairs are
/// exact double roots of the quad mesh: both copies found (distinct vectors, Sturm count).
#[test]
fn kirchhoff_simply_supported_plate_peer_decks() {
    for deck in ["plate_cquad4_103", "plate_ctria3_103"] {
        let o = run(&peer_deck(deck));
        assert_sound(&o);
        let f = freqs(&o);
        assert_eq!(f.len(), 6);
        for (i, (a, b)) in f.iter().zip(golden_freqs(deck, "closed_form")).enumerate() {
            assert!(rel(*a, b) < 1e-2, "{deck} mode {}: {a} vs {b}", i + 1);
        }
        if deck == "plate_cquad4_103" {
            assert!(
                rel(f[1], f[2]) < 1e-8,
                "double root (1,2)/(2,1): {} {}",
                f[1],
                f[2]
            );
            assert!(
                rel(f[4], f[5]) < 1e-8,
                "double root (1,3)/(3,1): {} {}",
                f[4],
                f[5]
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Solids

/// Peer deck block_chexa_103 unchanged: PSOLID IN = 2 (field 5) selects 2x2x2 Gauss, and
/// solids get consistent mass by default (no PARAM,COUPMASS in the deck), i.e. the element of
/// NASTRAN-95 CIHEX1 and CalculiX C3D8. Golden frequencies: NASTRAN-95 MGIV 334.043 (x2),
/// 1517.284, 1810.772 (x2), 2606.181 Hz (7 printed digits), CalculiX 2.20 C3D8 334.043,
/// 1517.28, 1810.77, 2606.18 Hz (6 digits; tests/golden/peer/modes_103.json, from
/// peers/REPORT.md section 5). IN = 2 without ISOP=FULL is MSC's "reduced shear", which gearfe
/// does not have: exactly one W2004 at the PSOLID IN field.
#[test]
fn block_chexa_103_unchanged_vs_nastran95_and_calculix_c3d8() {
    let o = run(&peer_deck("block_chexa_103"));
    assert_sound(&o);
    let f = freqs(&o);
    eprintln!("block_chexa_103 unchanged: {f:?}");
    assert_eq!(f.len(), 6);
    for (a, b) in f.iter().zip(golden_freqs("block_chexa_103", "n95-MGIV")) {
        assert!(rel(*a, b) < 1e-5, "{a} vs NASTRAN-95 {b}");
    }
    for (a, b) in f.iter().zip(golden_freqs("block_chexa_103", "ccx-C3D8")) {
        // Half a unit in the 6th printed digit.
        assert!(rel(*a, b) < 5e-6, "{a} vs C3D8 {b}");
    }
    assert!(rel(f[0], f[1]) < 1e-8 && rel(f[3], f[4]) < 1e-8, "{f:?}");
    let w: Vec<_> = o.diagnostics.iter().filter(|d| d.code == "W2004").collect();
    assert_eq!(w.len(), 1, "one W2004 per PSOLID");
    let span = w[0].span.expect("W2004 located");
    // "PSOLID         1       1       0       2": the IN value "2" is at column 40.
    assert_eq!((span.line, span.col), (17, 40), "{span:?}");
}

/// block_chexa_103 with PSOLID IN blank (our incompatible-mode CHEXA, MSC's bubble default)
/// and the default consistent solid mass vs CalculiX C3D8I 328.422 (x2), 1515.56, 1779.30
/// (x2), 2599.26 Hz. CalculiX keeps the bubble modes as DOFs with inertia, we condense them
/// statically, so the higher modes differ slightly (same stiffness: docs/VERIFICATION.md,
/// `calculix_c3d8i_reproduced_with_bubble_dofs`): f1 to 0.02 %, all six within 0.35 %. No
/// W2004 (IN blank).
#[test]
fn block_chexa_103_incompatible_modes_vs_calculix_c3d8i() {
    let p = edited_peer_deck("block_chexa_103", &[("PSOLID", "PSOLID,1,1,0")], &[]);
    let o = run(&p);
    assert_sound(&o);
    let f = freqs(&o);
    eprintln!("block_chexa_103 IN blank: {f:?}");
    let c3d8i = golden_freqs("block_chexa_103", "ccx-C3D8I");
    assert!(rel(f[0], c3d8i[0]) < 2e-4, "{} vs {}", f[0], c3d8i[0]);
    for (a, b) in f.iter().zip(&c3d8i) {
        assert!(rel(*a, *b) < 3.5e-3, "{a} vs C3D8I {b}");
    }
    assert!(o.diagnostics.iter().all(|d| d.code != "W2004"));
    // IN = BUBBLE and IN = 0 are the same element as IN blank.
    for card in ["PSOLID,1,1,0,BUBBLE", "PSOLID,1,1,0,0"] {
        let p = edited_peer_deck("block_chexa_103", &[("PSOLID", card)], &[]);
        for (a, b) in freqs(&run(&p)).iter().zip(&f) {
            assert!(rel(*a, *b) < 1e-10, "{card}: {a} vs {b}");
        }
    }
}

/// PARAM,COUPMASS,-1 given explicitly lumps the solids too (row sums at the corners). On the
/// 4 x 4 section of block_chexa_103 the lumped polar inertia is the 5-point trapezoid rule of
/// the exact one, which the consistent mass reproduces for a rigid rotation (linear field):
/// integral of y^2 over [-2h, 2h] = 16 h^3 / 3, trapezoid 6 h^3, ratio 1.125, so torsion
/// drops by 1 / sqrt(1.125) = 0.94281 (-5.72 %; warping adds a little), bending and axial
/// modes much less. Asserted:
/// torsion ratio lumped / consistent within 0.2 % of 1/sqrt(1.125); IN = 3 (3x3x3 Gauss) on
/// these rectangular bricks equals IN = 2 (2x2x2 is exact for constant Jacobians) to 1e-9.
#[test]
fn block_chexa_103_coupmass_minus1_lumps_solids_and_in3_equals_in2() {
    let consistent = freqs(&run(&peer_deck("block_chexa_103")));
    let lumped = run(&edited_peer_deck(
        "block_chexa_103",
        &[],
        &["PARAM,COUPMASS,-1"],
    ));
    assert_sound(&lumped);
    let fl = freqs(&lumped);
    eprintln!("block_chexa_103 COUPMASS -1: {fl:?}");
    let ratio = fl[2] / consistent[2];
    let want = 1.0 / 1.125f64.sqrt();
    assert!(
        rel(ratio, want) < 2e-3,
        "torsion {} / {}: {ratio} vs {want}",
        fl[2],
        consistent[2]
    );
    assert!(
        fl[0] < consistent[0] && rel(fl[0], consistent[0]) < 2e-2,
        "{fl:?}"
    );
    let in3 = run(&edited_peer_deck(
        "block_chexa_103",
        &[("PSOLID", "PSOLID,1,1,0,3")],
        &[],
    ));
    assert_sound(&in3);
    for (a, b) in freqs(&in3).iter().zip(&consistent) {
        assert!(rel(*a, *b) < 1e-9, "IN=3 {a} vs IN=2 {b}");
    }
    assert_eq!(
        in3.diagnostics.iter().filter(|d| d.code == "W2004").count(),
        1
    );
}

/// block_chexa_103 with ISOP = FULL (2x2x2 Gauss, the C3D8 / NASTRAN-95 CIHEX1 element) and
/// the consistent mass those peers use: NASTRAN-95 FEER frequencies to 1e-5, CalculiX C3D8
/// to its 6 printed digits.
#[test]
fn block_chexa_103_full_integration_vs_nastran95_and_c3d8() {
    let p = edited_peer_deck(
        "block_chexa_103",
        &[
            ("PSOLID", "PSOLID,1,1,0,2,,FULL"),
            ("EIGRL", "EIGRL,10,,,12"),
        ],
        &["PARAM,COUPMASS,1"],
    );
    let o = run(&p);
    assert_sound(&o);
    let f = freqs(&o);
    assert_eq!(f.len(), 12);
    // NASTRAN-95 MGIV (Givens): all 12 incl. both copies of the 4350.287 Hz double root,
    // which its FEER run missed (its first 7 agree).
    for (a, b) in f.iter().zip(golden_freqs("block_chexa_103", "n95-MGIV")) {
        assert!(rel(*a, b) < 1e-5, "{a} vs NASTRAN-95 {b}");
    }
    for (a, b) in f
        .iter()
        .zip(golden_freqs("block_chexa_103", "n95-FEER"))
        .take(7)
    {
        assert!(rel(*a, b) < 1e-5, "{a} vs NASTRAN-95 FEER {b}");
    }
    for (a, b) in f.iter().zip(golden_freqs("block_chexa_103", "ccx-C3D8")) {
        // Half a unit in the 6th printed digit.
        assert!(rel(*a, b) < 5e-6, "{a} vs C3D8 {b}");
    }
}

/// Range request: all modes with 1000 Hz <= f <= 5000 Hz of the block; the count equals the
/// Sturm count n(V2) - n(V1), and the list equals the corresponding slice of a lowest-ND run.
#[test]
fn range_request_count_equals_sturm_count() {
    let p = edited_peer_deck("block_chexa_103", &[("EIGRL", "EIGRL,10,1000.,5000.")], &[]);
    let o = run(&p);
    assert_sound(&o);
    let f = freqs(&o);
    let st = o.results.subcases[0].sturm.clone().unwrap();
    assert_eq!(f.len(), st.count_below_upper);
    assert!(f.iter().all(|x| (1000.0..=5000.0).contains(x)), "{f:?}");
    let all = run(&edited_peer_deck(
        "block_chexa_103",
        &[("EIGRL", "EIGRL,10,,,14")],
        &[],
    ));
    let fa: Vec<f64> = freqs(&all)
        .into_iter()
        .filter(|x| (1000.0..=5000.0).contains(x))
        .collect();
    assert_eq!(f.len(), fa.len(), "{f:?} vs {fa:?}");
    for (a, b) in f.iter().zip(&fa) {
        assert!(rel(*a, *b) < 1e-9);
    }
}

/// Free-free cube (5x5x5 CHEXA, no SPC): exactly 6 rigid-body modes near 0, and the cube's
/// symmetry gives repeated elastic roots (multiplicity 2 and 3): every copy is found (the
/// Sturm count above each cluster equals the number found).
#[test]
fn free_free_cube_rigid_modes_and_repeated_roots() {
    let n = 5usize;
    let mut s = String::from("SOL 103\nCEND\nMETHOD = 10\nBEGIN BULK\nPARAM,COUPMASS,1\n");
    s.push_str("MAT1,1,2.1E+11,,0.3,7850.\nPSOLID,1,1,0,2,,FULL\n");
    let id = |i: usize, j: usize, k: usize| 1 + i + (n + 1) * (j + (n + 1) * k);
    for k in 0..=n {
        for j in 0..=n {
            for i in 0..=n {
                s.push_str(&format!(
                    "GRID,{},,{:.6},{:.6},{:.6},,456\n",
                    id(i, j, k),
                    i as f64 * 0.02,
                    j as f64 * 0.02,
                    k as f64 * 0.02
                ));
            }
        }
    }
    let mut e = 1;
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                s.push_str(&format!(
                    "CHEXA,{e},1,{},{},{},{},{},{}\n,{},{}\n",
                    id(i, j, k),
                    id(i + 1, j, k),
                    id(i + 1, j + 1, k),
                    id(i, j + 1, k),
                    id(i, j, k + 1),
                    id(i + 1, j, k + 1),
                    id(i + 1, j + 1, k + 1),
                    id(i, j + 1, k + 1)
                ));
                e += 1;
            }
        }
    }
    s.push_str("EIGRL,10,,,16\nENDDATA\n");
    let o = run(&temp_deck("free_cube", &s));
    assert_sound(&o);
    let sc = &o.results.subcases[0];
    assert_eq!(sc.extra["rigid_body_modes"].as_u64(), Some(6));
    let lam: Vec<f64> = sc.modes.iter().map(|m| m.eigenvalue).collect();
    assert!(lam[..6].iter().all(|l| l.abs() < 1e-8 * lam[6]), "{lam:?}");
    // Clusters of equal elastic eigenvalues (relative 1e-8).
    let mut clusters: Vec<usize> = Vec::new();
    let mut i = 6;
    while i < lam.len() {
        let mut j = i + 1;
        while j < lam.len() && rel(lam[j], lam[i]) < 1e-8 {
            j += 1;
        }
        clusters.push(j - i);
        i = j;
    }
    assert!(
        clusters.iter().any(|c| *c >= 2),
        "expected repeated roots in a cube, clusters {clusters:?} of {lam:?}"
    );
    // Every copy of each cluster: a range request [0, just above the cluster] returns exactly
    // the modes through the cluster, and its Sturm count (n(V2), an L D L^T inertia) agrees.
    let path = temp_deck("free_cube", &s);
    let (model, _, _, _) = gearfe::cli::run::load_model(&path).unwrap();
    let lib = gearfe::assembly::Library::for_model(&model);
    let mut through = 6;
    eprintln!("free cube elastic clusters {clusters:?}, lambda {lam:?}");
    for c in clusters.iter().take(4) {
        through += c;
        if through >= lam.len() {
            break;
        }
        let f_top = sc.modes[through - 1].frequency_hz;
        let f_next = sc.modes[through].frequency_hz;
        let req = ModeRequest {
            v2_hz: Some(0.5 * (f_top + f_next)),
            nd: None,
            ..ModeRequest::lowest(0)
        };
        let ms = modes::solve_model_with(&model, &model.subcases[0], &lib, &req).unwrap();
        assert_eq!(
            ms.modes.len(),
            through,
            "cluster of {c} ending at {f_top} Hz"
        );
        assert_eq!(ms.modes.sturm.count, through);
        for (a, b) in ms.modes.eigenvalues[6..].iter().zip(&lam[6..through]) {
            assert!(rel(*a, *b) < 1e-9);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Library entry point and outputs

/// `solvers::modes::solve_model` (the Model entry point) and `solvers::modes::solve` (plain
/// K, M on a pattern) agree with the deck run; residuals and M-orthonormality hold.
#[test]
fn library_entry_points_agree_with_the_run() {
    let path = peer_deck("block_chexa_103");
    let (model, _, _, _) = gearfe::cli::run::load_model(&path).unwrap();
    let lib = gearfe::assembly::Library::for_model(&model);
    let ms = modes::solve_model(&model, &model.subcases[0], &lib).unwrap();
    let o = run(&path);
    for (a, b) in ms.modes.frequencies_hz().iter().zip(freqs(&o)) {
        assert!(rel(*a, b) < 1e-10);
    }
    // Plain-matrix entry point on the same system.
    let pattern = gearfe::assembly::Pattern::build(&model, &ms.dofs);
    let kv = gearfe::assembly::assemble(&model, &ms.dofs, &pattern, |e| lib.stiffness(&model, e))
        .unwrap();
    let mv =
        gearfe::assembly::assemble(&model, &ms.dofs, &pattern, |e| lib.mass(&model, e)).unwrap();
    let m2 = modes::solve(&pattern, &kv, &mv, &ModeRequest::lowest(6)).unwrap();
    for (a, b) in m2.eigenvalues.iter().zip(&ms.modes.eigenvalues) {
        assert!(rel(*a, *b) < 1e-10);
    }
    // M-orthonormal shapes: phi_i^T M phi_j = delta_ij.
    let sym = gearfe::solvers::lanczos::SymCsc {
        pattern: &pattern,
        values: &mv,
    };
    let n = pattern.n();
    let mut mx = vec![0.0; n];
    for i in 0..6 {
        sym.mul_vec(&m2.shape(i), &mut mx);
        for j in 0..6 {
            let d: f64 = m2.shape(j).iter().zip(&mx).map(|(a, b)| a * b).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((d - want).abs() < 1e-9, "phi_{i} M phi_{j} = {d}");
        }
    }
    assert!(m2.residuals.iter().all(|r| *r < 1e-8));
}

/// NORM = MAX: the largest free component of each shape is +1 and the generalized mass is
/// x^T M x of that shape (frequencies unchanged).
#[test]
fn eigrl_norm_max() {
    let p = edited_peer_deck(
        "cbar_cantilever_103",
        &[("EIGRL", "EIGRL,10,,,6,,,,MAX")],
        &[],
    );
    let o = run(&p);
    let base = run(&peer_deck("cbar_cantilever_103"));
    for (a, b) in freqs(&o).iter().zip(freqs(&base)) {
        assert!(rel(*a, b) < 1e-10);
    }
    let model = o.model.as_ref().unwrap();
    let _ = model;
    for (ms, m) in o.modal[0].shapes_g.iter().zip(&o.results.subcases[0].modes) {
        let max = ms
            .iter()
            .fold(0.0f64, |a, v| if v.abs() > a.abs() { *v } else { a });
        assert!((max - 1.0).abs() < 1e-12, "max component {max}");
        assert!(m.generalized_mass > 0.0 && (m.generalized_mass - 1.0).abs() > 1e-3);
        assert!(rel(m.generalized_stiffness / m.generalized_mass, m.eigenvalue) < 1e-9);
    }
}

/// Outputs: gearfe-results/1 JSON with modes and Sturm row, eigenvalue CSV, f06 table, and a
/// legacy VTK file with one point vector per mode over every grid and VTK cell type 12
/// (hexahedron) for each CHEXA.
#[test]
fn outputs_json_csv_f06_vtk() {
    let p = edited_peer_deck("block_chexa_103", &[("ECHO", "DISPLACEMENT = ALL")], &[]);
    let mut o = run(&p);
    let dir = std::env::temp_dir().join(format!("gearfe_modes_out_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_outputs(&mut o, &dir, "blk", Formats::parse("all").unwrap()).unwrap();
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("blk.json")).unwrap()).unwrap();
    assert_eq!(json["format"], "gearfe-results/1");
    assert_eq!(json["solution"], 103);
    let sc = &json["subcases"][0];
    assert_eq!(sc["modes"].as_array().unwrap().len(), 6);
    let f1 = sc["modes"][0]["frequency_hz"].as_f64().unwrap();
    let lam = sc["modes"][0]["eigenvalue"].as_f64().unwrap();
    assert!(rel(f1, lam.sqrt() / (2.0 * PI)) < 1e-12);
    assert_eq!(sc["sturm"]["found"], sc["sturm"]["count_below_upper"]);
    assert_eq!(sc["eigenvectors"].as_array().unwrap().len(), 6);
    let shapes: Vec<&str> = sc["mode_shapes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(shapes.contains(&"blk_sc1_modes.vtk"), "{shapes:?}");
    assert!(shapes.contains(&"blk_sc1_mode_shapes.csv"), "{shapes:?}");
    let csv = std::fs::read_to_string(dir.join("blk_sc1_eigenvalues.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7);
    let f06 = std::fs::read_to_string(dir.join("blk.f06")).unwrap();
    assert!(f06.contains("R E A L   E I G E N V A L U E S"));
    assert!(f06.contains("NONE MISSED"));
    assert!(f06.contains("R E A L   E I G E N V E C T O R   N O .   6"));
    let vtk = std::fs::read_to_string(dir.join("blk_sc1_modes.vtk")).unwrap();
    let model = o.model.as_ref().unwrap();
    assert!(vtk.starts_with("# vtk DataFile Version 3.0\n"));
    assert!(vtk.contains(&format!("POINTS {} double", model.nodes.len())));
    assert!(vtk.contains(&format!("CELLS {} {}", 320, 320 * 9)));
    let types = vtk.split("CELL_TYPES 320\n").nth(1).unwrap();
    assert!(types.lines().take(320).all(|l| l == "12"));
    assert_eq!(vtk.matches("VECTORS mode_").count(), 6);
}

// ---------------------------------------------------------------------------------------
// Free-free beams with lumped mass (issue 21: refused with E3104 "K has 1 negative
// eigenvalue", no location).

/// Issue 21's reproducer: a free-free straight CBAR line with the default lumped mass. Its
/// rotation about its own axis has neither stiffness nor mass (lumped CBAR mass carries no
/// torsional inertia), so K - sigma M is singular at every sigma. It solves: the mechanism is
/// held at zero with W3105 naming the grids, the five massive rigid-body modes and the
/// Euler-Bernoulli bending modes (Blevins table 8-1) follow.
#[test]
fn free_free_lumped_cbar_line_solves_with_mechanism_warning() {
    let deck = cbar_beam(40, false, 11).replace("PARAM,COUPMASS,1\n", "");
    let o = run(&temp_deck("freefree40_lumped", &deck));
    assert_sound(&o);
    let w: Vec<_> = o.diagnostics.iter().filter(|d| d.code == "W3105").collect();
    assert_eq!(w.len(), 1, "{}", o.diagnostics.render(&o.sources));
    // The held equation is a rotation about the line (x): component 4 of one of its grids.
    assert!(w[0].message.contains(" component 4"), "{}", w[0].message);
    assert!(w[0].span.is_some());
    let sc = &o.results.subcases[0];
    assert_eq!(sc.extra["rigid_body_modes"].as_u64(), Some(5));
    let f = freqs(&o);
    let exact = beam_bending(&FREE_FREE_BL, 6);
    for (i, (a, b)) in f[5..].iter().zip(&exact).enumerate() {
        // Lumped mass underestimates: measured 0.59 % at mode 6 (517.21 vs 520.26 Hz).
        assert!(rel(*a, *b) < 1e-2, "elastic mode {}: {a} vs {b}", i + 1);
    }
}

/// A free-free plane L-frame of lumped CBARs: no massless direction, so six rigid-body modes
/// near 0 and no warning.
#[test]
fn free_free_lumped_cbar_frame_has_six_rigid_body_modes() {
    let mut s = String::from(
        "SOL 103\nCEND\nMETHOD = 10\nBEGIN BULK\nMAT1,1,2.1E+11,,0.3,7850.\n\
         PBAR,1,1,0.0002,2.E-9,8.E-9,5.E-9\n",
    );
    let n = 10;
    for i in 0..=n {
        s.push_str(&format!(
            "GRID,{},,{:.6},0.,0.\n",
            i + 1,
            i as f64 / n as f64
        ));
    }
    for i in 1..=n {
        s.push_str(&format!(
            "GRID,{},,1.,{:.6},0.\n",
            n + 1 + i,
            i as f64 / n as f64
        ));
    }
    for i in 0..2 * n {
        s.push_str(&format!("CBAR,{},1,{},{},0.,0.,1.\n", i + 1, i + 1, i + 2));
    }
    s.push_str("EIGRL,10,,,10\nENDDATA\n");
    let o = run(&temp_deck("lframe_lumped", &s));
    assert!(!o.diagnostics.iter().any(|d| d.code == "W3105"));
    assert_six_rigid_body_modes(&o);
}

/// Sturm check and residuals sound, exactly six rigid-body modes, each below 1e-6 of the first
/// elastic eigenvalue.
fn assert_six_rigid_body_modes(o: &RunOutput) {
    assert_sound(o);
    let sc = &o.results.subcases[0];
    assert_eq!(
        sc.extra["rigid_body_modes"].as_u64(),
        Some(6),
        "{:?}",
        freqs(o)
    );
    for m in sc.modes.iter().take(6) {
        assert!(
            m.eigenvalue.abs() < 1e-6 * sc.modes[6].eigenvalue,
            "{:e}",
            m.eigenvalue
        );
    }
}

/// A free-free CQUAD4 plate stiffened by a CBEAM along one edge (lumped mass): six rigid-body
/// modes, and the first elastic one well above them.
#[test]
fn free_free_plate_with_cbeam_stiffener_has_six_rigid_body_modes() {
    let mut s = String::from(
        "SOL 103\nCEND\nMETHOD = 10\nBEGIN BULK\nMAT1,1,2.1E+11,,0.3,7850.\n\
         PSHELL,1,1,0.002,1\nPBEAM,2,1,0.0002,2.E-9,8.E-9,,5.E-9\n",
    );
    let n = 6;
    let id = |i: usize, j: usize| i * (n + 1) + j + 1;
    for i in 0..=n {
        for j in 0..=n {
            s.push_str(&format!(
                "GRID,{},,{:.6},{:.6},0.\n",
                id(i, j),
                j as f64 / n as f64,
                i as f64 / n as f64
            ));
        }
    }
    let mut e = 0;
    for i in 0..n {
        for j in 0..n {
            e += 1;
            s.push_str(&format!(
                "CQUAD4,{e},1,{},{},{},{}\n",
                id(i, j),
                id(i, j + 1),
                id(i + 1, j + 1),
                id(i + 1, j)
            ));
        }
    }
    for j in 0..n {
        e += 1;
        s.push_str(&format!(
            "CBEAM,{e},2,{},{},0.,0.,1.\n",
            id(0, j),
            id(0, j + 1)
        ));
    }
    s.push_str("EIGRL,10,,,10\nENDDATA\n");
    let o = run(&temp_deck("plate_cbeam_lumped", &s));
    assert_six_rigid_body_modes(&o);
}

/// Issue 21: E3104 carried no location. A grounded spring of negative stiffness under a mass
/// (K indefinite): the error names the subcase, its EIGRL and the GRID and component of the
/// first negative pivot, and points at that GRID's card.
#[test]
fn negative_stiffness_e3104_names_subcase_eigrl_and_grid() {
    let deck = "SOL 103\nCEND\nSUBCASE 7\n  METHOD = 10\nBEGIN BULK\n\
                GRID,1,,0.,0.,0.,,23456\nGRID,2,,1.,0.,0.,,23456\n\
                CONM2,11,1,,2.\nCONM2,12,2,,2.\n\
                CELAS2,1,1000.,1,1\nCELAS2,2,-3000.,2,1\nCELAS2,3,1000.,1,1,2,1\n\
                EIGRL,10,,,2\nENDDATA\n";
    let p = temp_deck("negative_spring", deck);
    let f = run_deck(&p).expect_err("K indefinite");
    let d = f
        .diagnostics
        .iter()
        .find(|d| d.code == "E3104")
        .unwrap_or_else(|| panic!("{}", f.render()));
    assert!(
        d.message
            .starts_with("subcase 7 (METHOD = 10, EIGRL 10): K has 1 negative eigenvalue"),
        "{}",
        d.message
    );
    assert!(d.message.contains("component 1"), "{}", d.message);
    let line = d.span.map(|s| s.line);
    assert!(
        matches!(line, Some(6) | Some(7)),
        "{:?}: {}",
        line,
        f.render()
    );
}
