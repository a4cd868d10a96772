//! `gearfe bench`: time gearfe's normal-modes solve on the built-in hexa8 cubes (the peers'
//! `gen_block.py` anchor) or on given SOL 103 decks, print a table, and optionally put the
//! committed peer timings (`docs/perf/peer_timings.json`) next to it. `--export-mtx` writes the
//! free-set K and M of each model as Matrix Market instead, for the scipy eigsh + CHOLMOD anchor
//! (`tools/bench/eigsh_cholmod.py`).
//!
//! Every model runs through the same path as `gearfe run` ([`super::run::run_deck`]), so the
//! times are those a user sees; phase times come from the run's `timing_s` [s].

use super::{CliError, Outcome};
use crate::assembly::{self, Library, Pattern};
use crate::output::results::RunResults;
use clap::Args;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// SOL 103 decks to run. Without decks, built-in hexa8 cubes of `--sizes` are generated.
    pub decks: Vec<PathBuf>,
    /// Cube sizes N of the built-in set: N^3 CHEXA, 3(N+1)^3 - 3(N+1)^2 free DOF
    /// (10 = 3,630; 15 = 11,520; 20 = 26,460; 25 = 50,700; 30 = 86,490; 69 = 1,014,300).
    #[arg(long, value_delimiter = ',', default_value = "10,15,20")]
    pub sizes: Vec<usize>,
    /// Modes requested of the built-in cubes (EIGRL ND).
    #[arg(long, default_value_t = 20)]
    pub modes: u32,
    /// Element formulation of the built-in cubes: `full` = 2x2x2 Gauss hexa with consistent
    /// mass (PSOLID ISOP=FULL, PARAM,COUPMASS,1: the element of CalculiX C3D8 and NASTRAN-95
    /// CIHEX1, so frequencies compare to 1e-6); `default` = the gen_block.py deck unchanged
    /// (its PSOLID IN = 2 now selects the same 2x2x2 element and solids default to consistent
    /// mass, so the numbers are the same, with warning W2004).
    #[arg(long, default_value = "full")]
    pub formulation: String,
    /// Peer timing JSON for side-by-side columns (written by tools/bench/summarize.py).
    #[arg(long)]
    pub peers: Option<PathBuf>,
    /// Write the free-set K and M (lower triangle, symmetric Matrix Market, SI units of the
    /// deck) of each model to DIR/<model>/{K,M}.mtx and skip the eigen-solve.
    #[arg(long)]
    pub export_mtx: Option<PathBuf>,
    /// Directory for the generated decks and the bench JSON (`bench.json`).
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
}

/// One row of the table.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct BenchRow {
    pub model: String,
    pub dof: usize,
    pub nnz_k: usize,
    pub nnz_l: Option<u64>,
    pub timing_s: BTreeMap<String, f64>,
    pub total_s: f64,
    pub modes_found: usize,
    pub sturm_count: Option<usize>,
    pub sturm_ok: Option<bool>,
    pub max_residual: Option<f64>,
    pub f1_hz: Option<f64>,
    pub f_last_hz: Option<f64>,
    pub peak_rss_mib: Option<f64>,
    pub threads: usize,
}

/// Reset the peak-RSS counter of this process (Linux `clear_refs` 5); false if unsupported.
fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Peak resident set size [MiB] since the last reset (Linux `VmHWM`).
fn peak_rss_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// The built-in cube deck of size `n` in the chosen formulation.
pub fn cube_deck(n: usize, modes: u32, formulation: &str) -> Result<String, CliError> {
    let text = crate::deck::generate::hexa8_block_deck(n, n, n, modes);
    match formulation {
        "default" => Ok(text),
        "full" => Ok(to_full_formulation(&text)),
        other => Err(CliError::new(format!(
            "error: unknown --formulation `{other}` (expected full or default)"
        ))),
    }
}

/// gen_block deck -> PSOLID ISOP=FULL plus PARAM,COUPMASS,1 (same element as C3D8/CIHEX1).
pub fn to_full_formulation(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 64);
    for line in text.lines() {
        if line.starts_with("PSOLID") && line.len() <= 40 {
            // fields 6 (STRESS) blank, 7 (ISOP) = FULL
            let _ = writeln!(out, "{line:<48}{:>8}", "FULL");
        } else {
            out.push_str(line);
            out.push('\n');
        }
        if line.trim_end().eq_ignore_ascii_case("BEGIN BULK") {
            out.push_str("PARAM   COUPMASS       1\n");
        }
    }
    out
}

fn row_from(model: &str, r: &RunResults, wall: f64, peak: Option<f64>) -> BenchRow {
    let sc = r.subcases.first();
    let modes = sc.map(|s| s.modes.as_slice()).unwrap_or(&[]);
    let extra_u64 = |k: &str| {
        sc.and_then(|s| s.extra.get(k))
            .and_then(|v| v.as_u64())
            .or_else(|| r.timing_s.get(k).map(|v| *v as u64))
    };
    let sturm = sc.and_then(|s| s.sturm.as_ref());
    BenchRow {
        model: model.to_string(),
        dof: r.model.f_set,
        nnz_k: r.model.nnz,
        nnz_l: extra_u64("nnz_l").or_else(|| extra_u64("nnz_factor")),
        timing_s: r.timing_s.clone(),
        total_s: wall,
        modes_found: modes.len(),
        sturm_count: sturm.map(|s| s.count_below_upper),
        sturm_ok: sturm.map(|s| s.count_below_upper == s.found),
        max_residual: modes.iter().map(|m| m.residual).reduce(f64::max),
        f1_hz: modes.first().map(|m| m.frequency_hz),
        f_last_hz: modes.last().map(|m| m.frequency_hz),
        peak_rss_mib: peak,
        threads: rayon::current_num_threads(),
    }
}

/// Free-set K and M of `deck` (first subcase's SPC set) as Matrix Market files in `dir`.
pub fn export_mtx(deck: &Path, dir: &Path) -> Result<(usize, usize), CliError> {
    let (model, _diags, _sources, _) =
        super::run::load_model(deck).map_err(|f| CliError::new(f.render()))?;
    let lib = Library::for_model(&model);
    let spc = model.subcases.first().and_then(|s| s.spc);
    let touched = assembly::assemble::touched_components(&model, |e| lib.touched(&model, e));
    let (dofs, _summary, diags) = crate::model::constraints::dof_map(&model, spc, &touched);
    if let Some(d) = diags.iter().find(|d| d.is_error()) {
        return Err(CliError::new(format!("error: {}: {}", d.code, d.message)));
    }
    let pattern = Pattern::build(&model, &dofs);
    let fail = |f: Vec<assembly::ElementFailure>| {
        let d = crate::solvers::element_failures(&model, f);
        CliError::new(
            d.iter()
                .map(|d| format!("error: {}: {}", d.code, d.message))
                .collect::<Vec<_>>()
                .join("\n"),
        )
    };
    let k =
        assembly::assemble(&model, &dofs, &pattern, |e| lib.stiffness(&model, e)).map_err(fail)?;
    let m = assembly::assemble(&model, &dofs, &pattern, |e| lib.mass(&model, e)).map_err(fail)?;
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::new(format!("error: cannot create {}: {e}", dir.display())))?;
    for (name, vals, what) in [("K.mtx", &k, "stiffness [N/m]"), ("M.mtx", &m, "mass [kg]")] {
        let text = matrix_market(&pattern, vals, what, deck);
        crate::fsio::write_file(&dir.join(name), text.as_bytes())?;
    }
    Ok((pattern.n(), pattern.nnz()))
}

/// Lower triangle of a pattern-valued matrix as `coordinate real symmetric` Matrix Market
/// (1-based; values printed shortest round-trip, so the file is exact).
pub fn matrix_market(pattern: &Pattern, vals: &[f64], what: &str, deck: &Path) -> String {
    let (cp, ri) = (pattern.col_ptr(), pattern.row_idx());
    let nnz = vals.iter().filter(|v| **v != 0.0).count();
    let mut s = String::with_capacity(nnz * 32 + 256);
    let _ = writeln!(s, "%%MatrixMarket matrix coordinate real symmetric");
    let _ = writeln!(
        s,
        "% gearfe free-set {what} of {} (F-set order: grid-major, components ascending)",
        deck.display()
    );
    let _ = writeln!(s, "{} {} {nnz}", pattern.n(), pattern.n());
    for j in 0..pattern.n() {
        for p in cp[j]..cp[j + 1] {
            if vals[p] != 0.0 {
                let _ = writeln!(s, "{} {} {:e}", ri[p] + 1, j + 1, vals[p]);
            }
        }
    }
    s
}

/// Peer timings keyed by model name, then peer name: wall time [s].
fn read_peers(path: &Path) -> Result<BTreeMap<String, BTreeMap<String, f64>>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::new(format!("error: cannot read {}: {e}", path.display())))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| CliError::new(format!("error: {}: {e}", path.display())))?;
    let mut out = BTreeMap::new();
    if let Some(models) = v.get("models").and_then(|m| m.as_object()) {
        for (name, peers) in models {
            let mut row = BTreeMap::new();
            if let Some(p) = peers.get("wall_s").and_then(|p| p.as_object()) {
                for (peer, t) in p {
                    if let Some(t) = t.as_f64() {
                        row.insert(peer.clone(), t);
                    }
                }
            }
            out.insert(name.clone(), row);
        }
    }
    Ok(out)
}

fn opt<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map_or("-".into(), |v| v.to_string())
}

/// The printed table.
pub fn table(rows: &[BenchRow], peers: &BTreeMap<String, BTreeMap<String, f64>>) -> String {
    let peer_names: Vec<String> = {
        let mut n: Vec<String> = peers.values().flat_map(|p| p.keys().cloned()).collect();
        n.sort();
        n.dedup();
        n
    };
    let mut s = String::new();
    let _ = write!(
        s,
        "{:<18} {:>9} {:>11} {:>12} {:>8} {:>8} {:>8} {:>8} {:>8} {:>5} {:>11} {:>9} {:>9}",
        "model",
        "DOF",
        "nnz(K)",
        "nnz(L)",
        "assem s",
        "order s",
        "factor s",
        "modes s",
        "total s",
        "modes",
        "Sturm",
        "max res",
        "peak MiB"
    );
    for p in &peer_names {
        let _ = write!(s, " {:>16}", format!("{p} s (x)"));
    }
    s.push('\n');
    for r in rows {
        let t = |k: &str| r.timing_s.get(k).map_or("-".into(), |v| format!("{v:.3}"));
        let modes_t = r
            .timing_s
            .get("eigen")
            .or_else(|| r.timing_s.get("lanczos"))
            .or_else(|| r.timing_s.get("modes"))
            .or_else(|| r.timing_s.get("solve"))
            .map_or("-".into(), |v| format!("{v:.3}"));
        let sturm = match (r.sturm_count, r.sturm_ok) {
            (Some(c), Some(true)) => format!("{c} ok"),
            (Some(c), _) => format!("{c} MISS"),
            _ => "-".into(),
        };
        let _ = write!(
            s,
            "{:<18} {:>9} {:>11} {:>12} {:>8} {:>8} {:>8} {:>8} {:>8.3} {:>5} {:>11} {:>9} {:>9}",
            r.model,
            r.dof,
            r.nnz_k,
            opt(r.nnz_l),
            t("assemble"),
            t("analyse"),
            t("factor"),
            modes_t,
            r.total_s,
            r.modes_found,
            sturm,
            r.max_residual.map_or("-".into(), |v| format!("{v:.1e}")),
            r.peak_rss_mib.map_or("-".into(), |v| format!("{v:.0}")),
        );
        for p in &peer_names {
            let cell = peers
                .get(&r.model)
                .and_then(|m| m.get(p))
                .map_or("-".into(), |t| {
                    format!("{t:.2} ({:.1}x)", t / r.total_s.max(1e-9))
                });
            let _ = write!(s, " {cell:>16}");
        }
        s.push('\n');
    }
    s
}

pub fn run(args: &BenchArgs) -> Result<Outcome, CliError> {
    let set = crate::fsio::OutputSet::begin(&args.out, "gearfe bench")?;
    let mut decks: Vec<(String, PathBuf)> = Vec::new();
    if args.decks.is_empty() {
        let dir = set.dir().join("decks");
        for &n in &args.sizes {
            if n == 0 {
                return Err(CliError::new("error: --sizes: a cube size must be >= 1"));
            }
            let name = format!("block_{n}x{n}x{n}");
            let path = dir.join(format!("{name}.bdf"));
            crate::fsio::write_file(
                &path,
                cube_deck(n, args.modes, &args.formulation)?.as_bytes(),
            )?;
            decks.push((name, path));
        }
    } else {
        for d in &args.decks {
            let name = d
                .file_stem()
                .map_or("deck".into(), |s| s.to_string_lossy().to_string());
            decks.push((name, d.clone()));
        }
    }
    if let Some(dir) = &args.export_mtx {
        let mtx = crate::fsio::OutputSet::begin(dir, "gearfe bench --export-mtx")?;
        for (name, path) in &decks {
            let t0 = Instant::now();
            let (n, nnz) = export_mtx(path, &mtx.dir().join(name))?;
            println!(
                "{name}: {n} DOF, {nnz} stored entries (lower triangle) -> {} ({:.2} s)",
                dir.join(name).display(),
                t0.elapsed().as_secs_f64()
            );
        }
        mtx.commit()?;
        set.commit()?;
        return Ok(Outcome::Success);
    }
    let peers = match &args.peers {
        Some(p) => read_peers(p)?,
        None => BTreeMap::new(),
    };
    let mut rows = Vec::new();
    for (name, path) in &decks {
        let has_peak = reset_peak_rss();
        let t0 = Instant::now();
        let out = super::run::run_deck(path).map_err(|f| CliError::new(f.render()))?;
        let wall = t0.elapsed().as_secs_f64();
        let peak = if has_peak { peak_rss_mib() } else { None };
        if out.results.solution != 103 {
            return Err(CliError::new(format!(
                "error: {}: gearfe bench times SOL 103 decks (this is SOL {})",
                path.display(),
                out.results.solution
            )));
        }
        let row = row_from(name, &out.results, wall, peak);
        eprintln!(
            "{name}: {} DOF, {:.3} s, {} modes",
            row.dof, row.total_s, row.modes_found
        );
        rows.push(row);
    }
    print!("{}", table(&rows, &peers));
    println!(
        "times: wall [s]; order = symbolic analysis (METIS), factor = numeric factorization(s), modes = Lanczos + Sturm check + post-processing, total = whole run incl. parse; {} thread(s); peers: committed single-thread wall times, (x) = peer / gearfe total",
        rayon::current_num_threads()
    );
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "format": "gearfe-bench/1",
        "units": "seconds, MiB",
        "rows": rows,
    }))
    .map_err(|e| CliError::new(format!("error: {e}")))?;
    crate::fsio::write_file(&set.dir().join("bench.json"), json.as_bytes())?;
    set.commit()?;
    let failed = rows
        .iter()
        .any(|r| r.sturm_ok == Some(false) || r.modes_found == 0);
    Ok(if failed {
        Outcome::ChecksFailed
    } else {
        Outcome::Success
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // The full-formulation deck differs from gen_block.py's only in PSOLID ISOP and COUPMASS.
    #[test]
    fn full_formulation_sets_isop_and_coupmass() {
        let t = cube_deck(2, 5, "full").unwrap();
        let read = crate::deck::read_deck_str("cube.bdf", &t);
        assert!(!read.has_errors(), "{:?}", read.diagnostics);
        assert!(t.contains("PARAM   COUPMASS       1\n"));
        let ps = t.lines().find(|l| l.starts_with("PSOLID")).unwrap();
        assert_eq!(&ps[48..56], "    FULL");
        assert!(cube_deck(2, 5, "bogus").is_err());
    }

    // One full-integration hexa (unit cube, rho = 7850), x=0 face clamped: 4 free grids x 3 =
    // 12 DOF, a dense 12x12 lower triangle = 78 stored entries. The consistent-mass T1 block
    // summed over the free grids is rho * integral of (sum of free N_i)^2 = rho * int x^2 dV
    // = 7850/3 kg (closed form for the trilinear shape functions).
    #[test]
    fn matrix_market_single_hexa_mass_closed_form() {
        let dir = std::env::temp_dir().join(format!("gearfe-mtx-{}", std::process::id()));
        let deck = dir.join("cube.bdf");
        crate::fsio::write_file(&deck, cube_deck(1, 3, "full").unwrap().as_bytes()).unwrap();
        let (n, nnz) = export_mtx(&deck, &dir.join("mtx")).unwrap();
        assert_eq!((n, nnz), (12, 78));
        let m = std::fs::read_to_string(dir.join("mtx/M.mtx")).unwrap();
        assert!(m.starts_with("%%MatrixMarket matrix coordinate real symmetric"));
        let mut lines = m.lines().filter(|l| !l.starts_with('%'));
        let header: Vec<usize> = lines
            .next()
            .unwrap()
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        let mut count = 0;
        let mut t1_sum = 0.0;
        for l in lines {
            let f: Vec<&str> = l.split_whitespace().collect();
            let (r, c, v): (usize, usize, f64) = (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
            );
            assert!(r >= c && r <= 12);
            if (r - 1) % 3 == 0 && (c - 1) % 3 == 0 {
                t1_sum += if r == c { v } else { 2.0 * v };
            }
            count += 1;
        }
        assert_eq!(header, vec![12, 12, count]);
        assert!((t1_sum - 7850.0 / 3.0).abs() < 1e-9 * 7850.0, "{t1_sum}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
