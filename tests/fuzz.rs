//! Fuzzing on the stable toolchain, and the numeric-extremes sweep of the bundled decks.
//!
//! - `fuzz_*`: each reader (deck + model build, rig TOML, DTE TOML, te-record CSV,
//!   encoder-edges CSV) on mutated seed inputs from the repository, time-boxed
//!   (`GEARFE_FUZZ_SECS`, default 8 s per target) or `GEARFE_FUZZ_CASES` cases; asserts that
//!   no case panics. Driver: `tests/fuzz/mutate.rs`; usage: `docs/FUZZ.md`.
//! - `extremes_*`: every real field of the bundled decks set to each of [`SWEEP_VALUES`] one
//!   at a time and run through `run_deck`: a run may fail (with a diagnostic) but never
//!   succeed with a non-finite number in its results (JSON null, NaN/inf in the f06).

#[path = "fuzz/mutate.rs"]
mod mutate;

use gearfe::cli::run::run_deck;
use gearfe::deck::values::{classify, FieldKind};
use mutate::{seeds, Seed};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn report(name: &str, r: &mutate::Report) {
    println!(
        "fuzz {name}: {} cases in {:.1} s, {} panic(s)",
        r.cases,
        r.elapsed.as_secs_f64(),
        r.panics
    );
    for (case, seed, msg) in &r.first {
        println!("  case {case} (seed {seed}): {msg}");
    }
    assert_eq!(
        r.panics, 0,
        "{name}: {} of {} cases panicked; inputs in target/fuzz-failures/",
        r.panics, r.cases
    );
    assert!(r.cases > 0);
}

fn deck_target(path: &Path, text: &str) {
    // The seed's own path, so INCLUDEs of the seed resolve as in the repository.
    let read = gearfe::deck::read_deck_str(&path.display().to_string(), text);
    let _ = read.render();
    if !read.has_errors() {
        let (model, diags) = gearfe::model::build::build_model(&read.deck);
        if let Some(m) = &model {
            let limits = gearfe::elements::quality::QualityLimits::default();
            let _ = gearfe::assembly::quality::check_model(m, &limits);
        }
        let _ = diags.render(&read.sources);
    }
}

#[test]
fn fuzz_deck_reader_and_model_build() {
    // Decks up to 120 kB (the gear and gearbox meshes are 0.2-2.9 MB: slow cases, same cards).
    let s: Vec<Seed> = seeds(
        &["decks", "tests/data/peer_decks"],
        &[".bdf", ".dat", ".inc"],
        120_000,
        usize::MAX,
    );
    let r = mutate::run("deck", &s, 8.0, deck_target);
    report("deck", &r);
}

/// Mutated small decks solved end to end (`run_deck`: statics, modes, gaps): no panic, and a
/// run that succeeds has only finite numbers in its results.
#[test]
fn fuzz_deck_solve() {
    let s: Vec<Seed> = seeds(
        &[
            "decks/examples",
            "decks/verification",
            "tests/data/peer_decks",
        ],
        &[".bdf"],
        8_000,
        usize::MAX,
    );
    let dir = std::env::temp_dir().join(format!("gearfe-fuzz-solve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let non_finite = std::sync::atomic::AtomicUsize::new(0);
    let r = mutate::run("deck-solve", &s, 8.0, |p, t| {
        let path = dir.join(p.file_name().unwrap_or_default());
        if std::fs::write(&path, t).is_ok() {
            if let Ok(out) = run_deck(&path) {
                if non_finite_in(&out) {
                    non_finite.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let keep = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-failures");
                    let _ = std::fs::create_dir_all(&keep);
                    let _ = std::fs::write(keep.join("deck-solve-non-finite.bdf"), t);
                }
            }
        }
    });
    let _ = std::fs::remove_dir_all(&dir);
    report("deck-solve", &r);
    let n = non_finite.into_inner();
    println!("fuzz deck-solve: {n} successes with non-finite results");
    assert_eq!(n, 0, "non-finite success; input in target/fuzz-failures/");
}

#[test]
fn fuzz_rig_toml() {
    let s = seeds(&["decks/rigs"], &[".toml"], 1 << 20, usize::MAX);
    let r = mutate::run("rig", &s, 8.0, |p, t| {
        let _ = gearfe::gear::rig::Rig::from_toml_str(t, p);
    });
    report("rig", &r);
}

#[test]
fn fuzz_dte_toml() {
    let s = seeds(&["decks/dte"], &[".toml"], 1 << 20, usize::MAX);
    let r = mutate::run("dte", &s, 8.0, |p, t| {
        let _ = gearfe::gear::dynamic::params::DynParams::parse(p, t);
    });
    report("dte", &r);
}

fn csv_seeds(edges: bool) -> Vec<Seed> {
    // 600 lines: the header, and enough samples for the period and spacing checks.
    seeds(&["tests/data/te-cases"], &[".csv"], 1 << 24, 600)
        .into_iter()
        .filter(|s| s.text.contains("encoder-edges/") == edges)
        .collect()
}

#[test]
fn fuzz_te_record_reader() {
    let r = mutate::run("te-record", &csv_seeds(false), 8.0, |p, t| {
        let _ = gearfe::formats::te_record::TeRecord::parse(p, t);
    });
    report("te-record", &r);
}

#[test]
fn fuzz_encoder_edges_reader() {
    let r = mutate::run("encoder-edges", &csv_seeds(true), 8.0, |p, t| {
        let _ = gearfe::formats::encoder_edges::EncoderEdges::parse(p, t);
    });
    report("encoder-edges", &r);
}

// ---------------------------------------------------------------------------------------
// Numeric-extremes sweep.

/// The extremes of issue 21 ("+-1.+300, 1.-300, 5.-324 or 1.+-154"): beyond 1e154 squares
/// overflow, below 1e-154 they underflow; 5.-324 is the smallest subnormal.
const SWEEP_VALUES: [&str; 7] = [
    "1.+300", "-1.+300", "1.-300", "5.-324", "1.+154", "-1.+154", "1.-154",
];

/// A real field of a deck: line index and byte range of its slot (the whole 8- or 16-column
/// slot of a fixed-format field, the text between commas of a free-field one).
#[derive(Clone, Debug)]
struct RealField {
    line: usize,
    start: usize,
    end: usize,
    width: usize,
    card: String,
    number: usize,
}

/// The real fields of the bulk data of `text` (decks without tabs, as the bundled ones).
fn real_fields(text: &str) -> Vec<RealField> {
    let mut out = Vec::new();
    let mut bulk = false;
    let mut card = String::new();
    let mut base = 0usize;
    for (li, raw) in text.lines().enumerate() {
        let l = raw.split('$').next().unwrap_or("");
        let up = l.trim().to_ascii_uppercase();
        if !bulk {
            bulk = up.starts_with("BEGIN BULK");
            continue;
        }
        if up.starts_with("ENDDATA") {
            break;
        }
        if l.trim().is_empty() {
            continue;
        }
        let slots: Vec<(usize, usize, usize)> = if l.contains(',') {
            let mut v = Vec::new();
            let mut a = 0;
            for (i, c) in l.char_indices() {
                if c == ',' {
                    v.push((a, i, 0));
                    a = i + 1;
                }
            }
            v.push((a, l.len(), 0));
            v
        } else {
            let head = &l[..l.len().min(8)];
            let w = if head.trim_end().ends_with('*') {
                16
            } else {
                8
            };
            let mut v = vec![(0, l.len().min(8), 8)];
            let mut a = 8;
            while a < l.len() && v.len() < 1 + 64 / w {
                v.push((a, (a + w).min(l.len()), w));
                a += w;
            }
            v
        };
        let first = l[slots[0].0..slots[0].1].trim().trim_end_matches('*');
        let is_cont = first.is_empty() || first.starts_with('+') || first.starts_with('*');
        let per_line = if slots[0].2 == 16 { 4 } else { 8 };
        if !is_cont {
            card = first.to_ascii_uppercase();
            base = 2;
        }
        for (k, &(a, e, w)) in slots.iter().enumerate().skip(1).take(per_line) {
            if let FieldKind::Real(_) = classify(l[a..e].trim()) {
                out.push(RealField {
                    line: li,
                    start: a,
                    end: e,
                    width: w,
                    card: card.clone(),
                    number: base + k - 1,
                });
            }
        }
        base += per_line;
    }
    out
}

fn substitute(text: &str, f: &RealField, value: &str) -> String {
    let mut out = String::with_capacity(text.len() + 16);
    for (li, l) in text.split_inclusive('\n').enumerate() {
        if li == f.line {
            let rep = if f.width > 0 {
                format!("{value:<w$}", w = f.width)
            } else {
                value.to_string()
            };
            out.push_str(&l[..f.start]);
            out.push_str(&rep);
            out.push_str(&l[f.end..]);
        } else {
            out.push_str(l);
        }
    }
    out
}

fn sweep_decks() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut v = Vec::new();
    for d in ["decks/examples", "decks/verification", "decks/contact"] {
        if let Ok(rd) = std::fs::read_dir(root.join(d)) {
            v.extend(
                rd.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|x| x == "bdf")),
            );
        }
    }
    v.sort();
    v
}

/// Numbers that are not finite in the results: JSON numbers or nulls (serde_json writes
/// NaN/inf as null; text such as a TITLE "null" or "1e999" is a string, not counted), and
/// NaN/inf tokens of the f06 outside the deck's own text (title, labels, the deck path, the
/// diagnostics quoting fields).
fn non_finite_in(out: &gearfe::cli::run::RunOutput) -> bool {
    if !gearfe::output::finite::non_finite_paths(&out.results, 1).is_empty() {
        return true;
    }
    let mut f06 = gearfe::output::f06::render(&out.results);
    let r = &out.results;
    let mut texts = vec![r.title.clone(), r.deck.clone()];
    texts.extend(r.subcases.iter().map(|s| s.label.clone()));
    texts.extend(r.diagnostics.iter().map(|d| d.message.clone()));
    for t in texts.iter().filter(|t| !t.trim().is_empty()) {
        f06 = f06.replace(t.as_str(), "");
    }
    f06.split(|c: char| c.is_whitespace() || c == ',' || c == '=')
        .any(|t| t.parse::<f64>().is_ok_and(|v| !v.is_finite()))
}

#[derive(Default, Debug)]
struct SweepCount {
    runs: usize,
    errors: usize,
    successes: usize,
    non_finite_successes: usize,
    panics: usize,
    /// Solver errors (E3xxx) naming no grid, element or subcase and pointing at no card.
    unlocated: usize,
    by_code: BTreeMap<String, usize>,
    bad: Vec<String>,
}

/// A diagnostic that points at a card or names a grid, element or subcase.
fn located(d: &gearfe::diag::Diagnostic) -> bool {
    d.span.is_some()
        || d.card.is_some()
        || ["subcase", "GRID", "element", "CGAP", "increment"]
            .iter()
            .any(|w| d.message.contains(w))
}

/// Run `deck` with each selected field set to each sweep value.
fn sweep_deck(deck: &Path, select: impl Fn(&[RealField]) -> Vec<RealField>, c: &mut SweepCount) {
    let text = std::fs::read_to_string(deck).expect("bundled deck");
    let fields = select(&real_fields(&text));
    let dir = std::env::temp_dir().join(format!(
        "gearfe-extremes-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(deck.file_name().expect("deck name"));
    for f in &fields {
        for v in SWEEP_VALUES {
            std::fs::write(&path, substitute(&text, f, v)).expect("write temp deck");
            c.runs += 1;
            let r = std::panic::catch_unwind(|| run_deck(&path));
            match r {
                Err(_) => {
                    c.panics += 1;
                    c.bad.push(format!(
                        "{} {} field {} = {v}: panic",
                        deck.display(),
                        f.card,
                        f.number
                    ));
                }
                Ok(Err(fail)) => {
                    c.errors += 1;
                    // Issue 21: every solver error names where it arose.
                    for d in fail.diagnostics.iter().filter(|d| d.is_error()) {
                        if d.code.starts_with("E3") && !located(d) {
                            c.bad.push(format!(
                                "{} {} field {} = {v}: unlocated {}: {}",
                                deck.display(),
                                f.card,
                                f.number,
                                d.code,
                                d.message
                            ));
                            c.unlocated += 1;
                        }
                    }
                    let code = fail
                        .diagnostics
                        .iter()
                        .find(|d| d.is_error())
                        .map_or("?", |d| d.code);
                    *c.by_code.entry(code.to_string()).or_default() += 1;
                }
                Ok(Ok(out)) => {
                    c.successes += 1;
                    if non_finite_in(&out) {
                        c.non_finite_successes += 1;
                        c.bad.push(format!(
                            "{} line {} {} field {} = {v}: success with non-finite results",
                            deck.file_name()
                                .map(|s| s.to_string_lossy())
                                .unwrap_or_default(),
                            f.line + 1,
                            f.card,
                            f.number
                        ));
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_file(&path);
}

fn sweep_report(what: &str, c: &SweepCount) {
    println!(
        "extremes {what}: {} runs, {} errors ({} solver errors without a location), {} successes, {} successes with non-finite results, {} panics",
        c.runs, c.errors, c.unlocated, c.successes, c.non_finite_successes, c.panics
    );
    println!("  first error codes: {:?}", c.by_code);
    for b in c.bad.iter().take(20) {
        println!("  {b}");
    }
    assert_eq!(c.panics, 0, "{what}: panics");
    assert_eq!(c.non_finite_successes, 0, "{what}: non-finite successes");
    assert_eq!(c.unlocated, 0, "{what}: solver errors without a location");
    assert!(c.runs > 0);
}

/// CI sample: in each small deck, the first field of each (card, field number), every value.
#[test]
fn extremes_sample_of_bundled_decks_never_succeed_with_non_finite_results() {
    let mut c = SweepCount::default();
    for deck in sweep_decks() {
        if std::fs::metadata(&deck).map_or(true, |m| m.len() > 8_000) {
            continue;
        }
        sweep_deck(
            &deck,
            |fs| {
                let mut seen = std::collections::HashSet::new();
                fs.iter()
                    .filter(|f| seen.insert((f.card.clone(), f.number)))
                    .cloned()
                    .collect()
            },
            &mut c,
        );
    }
    sweep_report("sample", &c);
}

/// The whole sweep: every real field of every small bundled deck (examples, verification,
/// contact, the peer decks; under 8 kB) and, in the larger ones (meshes: the same cards
/// thousands of times), the first 8 occurrences of each (card, field number). Decks in
/// parallel. `cargo test --test fuzz extremes_full -- --ignored --nocapture`
#[test]
#[ignore]
fn extremes_full_sweep_of_bundled_decks() {
    use rayon::prelude::*;
    let mut decks = sweep_decks();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    if let Ok(rd) = std::fs::read_dir(root.join("tests/data/peer_decks")) {
        decks.extend(
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "bdf")),
        );
    }
    let counts: Vec<(PathBuf, SweepCount)> = decks
        .par_iter()
        .map(|deck| {
            let small = std::fs::metadata(deck).is_ok_and(|m| m.len() < 8_000);
            let mut c = SweepCount::default();
            sweep_deck(
                deck,
                |fs| {
                    if small {
                        return fs.to_vec();
                    }
                    let mut seen: BTreeMap<(String, usize), usize> = BTreeMap::new();
                    fs.iter()
                        .filter(|f| {
                            let n = seen.entry((f.card.clone(), f.number)).or_default();
                            *n += 1;
                            *n <= 8
                        })
                        .cloned()
                        .collect()
                },
                &mut c,
            );
            (deck.clone(), c)
        })
        .collect();
    let mut total = SweepCount::default();
    for (deck, c) in counts {
        println!(
            "  {}: {} runs, {} errors, {} non-finite successes",
            deck.display(),
            c.runs,
            c.errors,
            c.non_finite_successes
        );
        total.runs += c.runs;
        total.errors += c.errors;
        total.successes += c.successes;
        total.non_finite_successes += c.non_finite_successes;
        total.panics += c.panics;
        total.unlocated += c.unlocated;
        for (k, v) in c.by_code {
            *total.by_code.entry(k).or_default() += v;
        }
        total.bad.extend(c.bad);
    }
    sweep_report("full", &total);
}

// ---------------------------------------------------------------------------------------
// Reproducers of issue 21.

fn run_text(
    name: &str,
    text: &str,
) -> Result<gearfe::cli::run::RunOutput, gearfe::cli::run::RunFailure> {
    let dir = std::env::temp_dir().join(format!("gearfe-fuzz-repro-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write deck");
    let r = run_deck(&p);
    let _ = std::fs::remove_file(&p);
    r
}

fn spring_deck(k: &str, force: &str, moment: Option<&str>) -> String {
    let m = moment.map_or(String::new(), |m| format!("MOMENT,1,2,,{m},0.,0.,1.\n"));
    format!(
        "SOL 101\nCEND\nSUBCASE 1\n  SPC = 1\n  LOAD = 1\n  DISPLACEMENT = ALL\n  SPCFORCES = ALL\n\
         BEGIN BULK\nGRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nCELAS2,1,{k},1,1,2,1\n\
         CELAS2,2,1.,1,6,2,6\nSPC1,1,123456,1\nSPC1,1,2345,2\n\
         FORCE,1,2,,{force},1.,0.,0.\n{m}ENDDATA\n"
    )
}

fn codes(f: &gearfe::cli::run::RunFailure) -> Vec<&'static str> {
    f.diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.code)
        .collect()
}

/// Issue 21's smallest reproducer: CELAS2 K = 5.-324 (subnormal) under a unit force gave
/// t1 = inf with exit 0. The stiffness is now refused at its field.
#[test]
fn issue21_subnormal_celas2_stiffness_is_refused_at_the_field() {
    let f = run_text("celas2_subnormal.bdf", &spring_deck("5.-324", "1.", None))
        .expect_err("a subnormal stiffness must not solve");
    let d = f
        .diagnostics
        .iter()
        .find(|d| d.code == "E2011")
        .expect("E2011");
    assert!(d.message.contains("CELAS2 1 field 3 (K)"), "{}", d.message);
    assert_eq!(
        d.span.map(|s| (s.line, s.col)),
        Some((11, 10)),
        "{}",
        f.render()
    );
    // The same deck with K = 1. solves to u = F / K exactly: the check is not the solver's.
    let ok = run_text("celas2_unit.bdf", &spring_deck("1.", "1.", None)).expect("k = 1 solves");
    let t1 = ok.results.subcases[0].displacements[1].t1;
    assert!((t1 - 1.0).abs() < 1e-12, "t1 = {t1}");
}

/// A normal but tiny stiffness whose displacement overflows: 1e-300 under F = 1e10 is
/// u = 1e310 = inf. Not an input-range error (both values are in range): the solution check
/// names the grid and component and the load.
#[test]
fn issue21_overflowing_displacement_is_an_error_naming_the_grid() {
    let f = run_text("celas2_overflow.bdf", &spring_deck("1.-300", "1.+10", None))
        .expect_err("u = 1e310 must not be returned");
    assert_eq!(codes(&f), ["E3022"], "{}", f.render());
    let d = &f
        .diagnostics
        .iter()
        .find(|d| d.is_error())
        .expect("error")
        .clone();
    assert!(d.message.contains("GRID 2 component 1"), "{}", d.message);
    assert!(
        d.notes.iter().any(|n| n.contains("1.000e10")),
        "{:?}",
        d.notes
    );
    // Both stiffness-diagonal ends are named in the note (1e-300 and 1).
    assert!(
        d.notes.iter().any(|n| n.contains("ratio 1.000e300")),
        "{:?}",
        d.notes
    );
}

/// An infinite moment: issue 21's MOMENT of 1.+300 x 1.+300 is inf; every displacement was
/// NaN and the console said "reactions balance loads to 0.0e0". Such a field is now refused
/// (E2010); in-range values whose product still overflows (LOAD S x S1 x M = 1e450) are
/// refused at the load vector with the grid and component (E3020).
#[test]
fn issue21_infinite_moment_is_refused_not_balanced() {
    let f = run_text("moment_big.bdf", &spring_deck("1.", "1.", Some("1.+300")))
        .expect_err("|M| > 1e150 refused");
    let d = f
        .diagnostics
        .iter()
        .find(|d| d.code == "E2010")
        .expect("E2010");
    assert!(d.message.contains("MOMENT 1 field 5 (M)"), "{}", d.message);
    let deck = spring_deck("1.", "1.", Some("1.+150"))
        .replace("  LOAD = 1\n", "  LOAD = 10\n")
        .replace("ENDDATA", "LOAD,10,1.+150,1.+150,1\nENDDATA");
    let f = run_text("moment_inf.bdf", &deck).expect_err("an infinite moment must not solve");
    assert_eq!(codes(&f), ["E3020"], "{}", f.render());
    let d = f.diagnostics.iter().find(|d| d.is_error()).expect("error");
    assert!(
        d.message.contains("GRID 2 component 6 is inf"),
        "{}",
        d.message
    );
}

/// f64::max drops NaN (`0.0f64.max(NAN) == 0.0`), which made a NaN balance print as 0: the
/// NaN-propagating max the balance and residual use does not.
#[test]
fn nan_max_propagates_nan_where_f64_max_swallows_it() {
    use gearfe::solvers::statics::{max_abs, nan_max};
    assert_eq!(0.0f64.max(f64::NAN), 0.0);
    assert!(nan_max(0.0, f64::NAN).is_nan());
    assert!(nan_max(f64::NAN, 1.0).is_nan());
    assert_eq!(nan_max(2.0, 1.0), 2.0);
    assert!(max_abs(&[1.0, f64::NAN, 3.0]).is_nan());
    assert_eq!(max_abs(&[1.0, -4.0, 3.0]), 4.0);
}

// ---------------------------------------------------------------------------------------
// Numeric-extremes sweep, gear side: every number of the bundled rig and DTE files.

/// The same extremes in TOML syntax.
const TOML_EXTREMES: [&str; 7] = [
    "1e300", "-1e300", "1e-300", "5e-324", "1e154", "-1e154", "1e-154",
];

/// (line index, start, end) of every number on a `key = number` line of `text`.
fn toml_numbers(text: &str) -> Vec<(usize, usize, usize)> {
    let mut out = Vec::new();
    for (li, l) in text.lines().enumerate() {
        let code = l.split('#').next().unwrap_or("");
        let Some(eq) = code.find('=') else { continue };
        let v = code[eq + 1..].trim();
        if v.parse::<f64>().is_ok() {
            let start = eq + 1 + code[eq + 1..].find(v).unwrap_or(0);
            out.push((li, start, start + v.len()));
        }
    }
    out
}

fn replace_span(text: &str, (line, a, b): (usize, usize, usize), v: &str) -> String {
    let mut out = String::with_capacity(text.len() + 8);
    for (li, l) in text.split_inclusive('\n').enumerate() {
        if li == line {
            out.push_str(&l[..a]);
            out.push_str(v);
            out.push_str(&l[b..]);
        } else {
            out.push_str(l);
        }
    }
    out
}

fn all_finite<'a>(v: impl IntoIterator<Item = &'a f64>) -> bool {
    v.into_iter().all(|x| x.is_finite())
}

/// Each number of each bundled rig (static TE at its torque) and DTE file (one dynamic run at
/// 5 Hz and its torque) set to each extreme: refused at parse or solve, or solved with every
/// number finite; never a panic. `GEARFE_GEAR_SWEEP=all` takes every file, otherwise one of
/// each kind (CI).
#[test]
fn extremes_gear_files_never_succeed_with_non_finite_results() {
    use gearfe::gear::dynamic::params::DynParams;
    use gearfe::gear::dynamic::simulate::{excitation_for, Conditions, Simulator, SolverSettings};
    use gearfe::gear::ste::{run_rig, EvalOptions, SteOptions};
    let all = std::env::var("GEARFE_GEAR_SWEEP").is_ok_and(|v| v == "all");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = |dir: &str, one: &str| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).collect())
            .unwrap_or_default();
        v.retain(|p| p.extension().is_some_and(|x| x == "toml"));
        v.retain(|p| all || p.file_name().is_some_and(|n| n == one));
        v.sort();
        v
    };
    let (mut runs, mut refused, mut solved, mut bad) = (0usize, 0usize, 0usize, Vec::new());
    let mut case =
        |what: String, path: &Path, text: String, f: &dyn Fn(&Path, &str) -> Option<bool>| {
            runs += 1;
            match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(path, &text))) {
                Err(_) => bad.push(format!("{what}: panic")),
                Ok(None) => refused += 1,
                Ok(Some(true)) => solved += 1,
                Ok(Some(false)) => bad.push(format!("{what}: non-finite success")),
            }
        };
    let rig_case = |p: &Path, t: &str| -> Option<bool> {
        let rig = gearfe::gear::rig::Rig::from_toml_str(t, p).ok()?;
        let r = run_rig(
            &rig,
            rig.file.operating.torque_nm,
            &[],
            &SteOptions::default(),
            &EvalOptions::fast(),
        )
        .ok()?;
        Some(all_finite(
            r.te_arcsec
                .iter()
                .chain(&r.approach_m)
                .chain(&r.k_tangent_n_per_m)
                .chain(&r.position_load_n),
        ))
    };
    let dte_case = |p: &Path, t: &str| -> Option<bool> {
        let d = DynParams::parse(p, t).ok()?;
        let sim = Simulator::new(
            d.clone(),
            excitation_for(&d).ok()?,
            SolverSettings::default(),
        );
        let r = sim
            .run(&Conditions {
                speed_hz: 5.0,
                pinion_torque_nm: d.pinion_torque_nm,
                effects: Default::default(),
            })
            .ok()?;
        Some(all_finite(
            r.te_m.iter().chain(&r.static_te_m).chain(&r.force_n),
        ))
    };
    for (dir, one, f) in [
        (
            "decks/rigs",
            "thesis-steel-32-32.toml",
            &rig_case as &dyn Fn(&Path, &str) -> Option<bool>,
        ),
        ("decks/dte", "thesis-steel.toml", &dte_case),
    ] {
        for path in files(dir, one) {
            let text = std::fs::read_to_string(&path).expect("bundled file");
            // The file itself solves (else every refusal below would prove nothing).
            assert_eq!(f(&path, &text), Some(true), "{}", path.display());
            for span in toml_numbers(&text) {
                for v in TOML_EXTREMES {
                    let t = replace_span(&text, span, v);
                    let name = path.file_name().map(|n| n.to_string_lossy().to_string());
                    let what = format!("{} line {} = {v}", name.unwrap_or_default(), span.0 + 1);
                    case(what, &path, t, f);
                }
            }
        }
    }
    println!(
        "extremes gear files: {runs} runs, {refused} refused, {solved} solved finite, {} bad",
        bad.len()
    );
    for b in bad.iter().take(20) {
        println!("  {b}");
    }
    assert!(runs > 100, "{runs} runs");
    assert!(
        bad.is_empty(),
        "{} bad: {:?}",
        bad.len(),
        &bad[..bad.len().min(5)]
    );
}

/// Found by `fuzz_deck_solve`: NLPARM NINC = 4294967296 kept every increment's state and
/// exhausted the machine's memory (OOM kill, no message). NINC and MAXITER are bounded at
/// their fields.
#[test]
fn fuzz_found_nlparm_ninc_2_pow_32_is_refused_at_the_field() {
    let deck = |ninc: &str, maxiter: &str| {
        format!(
            "SOL 106\nCEND\nSPC = 1\nNLPARM = 1\nSUBCASE 1\n  LOAD = 1\n  DISP = ALL\nBEGIN BULK\n\
             GRID,1,,0.,0.,0.,,23456\nGRID,2,,1.,0.,0.\nCELAS2,1,1000.,1,1\n\
             PGAP,10,0.05,0.,1.+6,10.,0.\nCGAP,10,10,1,2,0.,1.,0.\nSPC1,1,123456,2\n\
             FORCE,1,1,0,20.,1.,0.,0.\nNLPARM,1,{ninc},,ITER,1,{maxiter},PW,NO\nENDDATA\n"
        )
    };
    let f = run_text("ninc_huge.bdf", &deck("4294967296", "25")).expect_err("NINC 2^32");
    let d = f.diagnostics.iter().find(|d| d.is_error()).expect("error");
    assert_eq!(d.code, "E1305", "{}", f.render());
    assert!(
        d.message
            .contains("NINC = 4294967296 exceeds the limit 10000"),
        "{}",
        d.message
    );
    assert_eq!(
        d.span.map(|s| (s.line, s.col)),
        Some((16, 10)),
        "{}",
        f.render()
    );
    let f = run_text("maxiter_huge.bdf", &deck("10", "99999999")).expect_err("MAXITER");
    assert!(f.render().contains("MAXITER"), "{}", f.render());
    // At the limits it solves: open gap, u = F / (k + KB) = 20 / 1010.
    let ok = run_text("ninc_limit.bdf", &deck("10000", "1000")).expect("NINC = 10000 solves");
    let sc = ok.results.subcases.last().expect("subcase");
    let t1 = sc
        .displacements
        .iter()
        .find(|g| g.grid == 1)
        .expect("grid 1")
        .t1;
    assert!((t1 - 20.0 / 1010.0).abs() < 1e-9, "t1 = {t1}");
}

/// Found by `fuzz_deck_solve`: decks/verification/gap_block_friction.bdf with grid 1 moved to
/// x = 0.8 (the gap axis skewed against the push) ran forever, memory growing (4.9 GB after
/// 12 min): the bisection count restarted after every converged increment, so the step halved
/// without bound until t + step == t "converged" at every pass. The step now stops at the
/// nominal increment / 2^5 and the run fails with E3110 at the CGAP.
#[test]
fn fuzz_found_sol106_skewed_friction_gap_ends_with_e3110() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("decks/verification/gap_block_friction.bdf"))
        .expect("bundled deck")
        .replace("GRID,1,,0.,1.,0.,,3456", "GRID,1,,0.8,1.,0.,,3456");
    assert!(text.contains("GRID,1,,0.8,1.,0.,,3456"));
    let f = run_text("skewed_friction.bdf", &text).expect_err("does not converge");
    let d = f.diagnostics.iter().find(|d| d.is_error()).expect("error");
    assert_eq!(d.code, "E3110", "{}", f.render());
    assert!(d.message.contains("after 5 bisection(s)"), "{}", d.message);
    assert!(d.message.contains("CGAP 1"), "{}", d.message);
}
