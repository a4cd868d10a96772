//! `gearfe ste`: loaded static transmission error of a rig over the basic mesh period, at one
//! torque or a torque sweep (parallel, with a progress bar); writes te-record/1, tables and
//! plots, and prints a summary table.

use super::{CliError, Outcome};
use crate::gear::compliance;
use crate::gear::effects::Effect;
use crate::gear::report::{self, ReportOptions, Summary};
use crate::gear::rig::{Rig, SolverMethod};
use crate::gear::ste::{EvalOptions, SteModel, SteOptions};
use clap::{Args, ValueEnum};
use rayon::prelude::*;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SolverArg {
    Exact,
    Simplex,
}

#[derive(Args, Debug)]
pub struct SteArgs {
    /// Rig file (gearfe-rig/1 TOML, see docs/RIG.md).
    pub input: PathBuf,
    /// Pinion torque(s) [N m] (comma separated); default: the rig's operating torque.
    #[arg(long, value_delimiter = ',')]
    pub torque: Vec<f64>,
    /// Torque sweep START:STOP:STEP [N m], inclusive (e.g. 20:70:10).
    #[arg(long)]
    pub sweep_torque: Option<String>,
    /// Mesh positions per mesh cycle (default: the rig's, 256).
    #[arg(long)]
    pub positions_per_mesh: Option<usize>,
    /// Face slices (default: the rig's).
    #[arg(long)]
    pub face_slices: Option<usize>,
    /// Treat the pairs in contact as independent (thesis eq. 3.1) even if the compliance files
    /// carry the rim coupling between neighbour teeth.
    #[arg(long)]
    pub independent_pairs: bool,
    /// Add an effect: NAME[=key=value,...] (repeatable; see docs/STE.md).
    #[arg(long = "with", value_name = "EFFECT")]
    pub with: Vec<String>,
    /// Contact solver (default: the rig's).
    #[arg(long, value_enum)]
    pub solver: Option<SolverArg>,
    /// Also write the analytic tooth-compliance/1 files of the rig's model (the generator).
    #[arg(long)]
    pub write_compliance: bool,
    /// Skip PNG figures (SVG are always written unless --no-plots).
    #[arg(long)]
    pub no_png: bool,
    /// Skip all figures.
    #[arg(long)]
    pub no_plots: bool,
    /// Output folder, replaced as a whole (default: out/ste/<rig name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Parse `START:STOP:STEP` (inclusive).
pub fn parse_sweep(s: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(':').collect();
    let nums: Result<Vec<f64>, _> = parts.iter().map(|p| p.trim().parse::<f64>()).collect();
    let nums = nums.map_err(|_| format!("--sweep-torque {s}: expected START:STOP:STEP numbers"))?;
    let [a, b, step] = nums[..] else {
        return Err(format!("--sweep-torque {s}: expected START:STOP:STEP"));
    };
    if !(step > 0.0 && b >= a && a > 0.0) {
        return Err(format!(
            "--sweep-torque {s}: need 0 < START <= STOP and STEP > 0"
        ));
    }
    let n = ((b - a) / step + 1e-9).floor() as usize;
    if n > 10_000 {
        return Err(format!("--sweep-torque {s}: more than 10000 torques"));
    }
    Ok((0..=n).map(|i| a + i as f64 * step).collect())
}

pub fn run(args: &SteArgs) -> Result<Outcome, CliError> {
    let set = crate::fsio::OutputSet::for_command(args.out.as_deref(), "ste", &args.input)?;
    let final_out = set.final_dir().to_path_buf();
    let out = set.dir();
    let rig = Rig::load(&args.input)?;
    let mut extra = Vec::new();
    for w in &args.with {
        let e =
            Effect::parse_with(w).map_err(|e| CliError::new(format!("error: --with {w}: {e}")))?;
        crate::gear::rig::check_tooth_lists(&e, rig.geometry.pinion.teeth, rig.geometry.gear.teeth)
            .map_err(|m| CliError::new(format!("error: --with {w}: {m}")))?;
        extra.push(e);
    }
    let mut torques = args.torque.clone();
    if let Some(s) = &args.sweep_torque {
        torques.extend(parse_sweep(s).map_err(|e| CliError::new(format!("error: {e}")))?);
    }
    if torques.is_empty() {
        torques.push(rig.torque_nm());
    }
    if let Some(t) = torques.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
        return Err(CliError::new(format!(
            "error: --torque {t}: must be > 0 N m (the pinion drives)"
        )));
    }
    let opts = SteOptions {
        positions_per_mesh: args.positions_per_mesh,
        face_slices: args.face_slices,
        reference_torque_nm: None,
        independent_pairs: args.independent_pairs,
    };
    let model = SteModel::new(&rig, &opts)
        .map_err(|e| CliError::new(format!("error: {}: {e}", args.input.display())))?;
    model
        .check_torque_sweep(torques.len())
        .map_err(|e| CliError::new(format!("error: --sweep-torque / --torque: {e}")))?;
    for w in &model.warnings {
        eprintln!("warning: {w}");
    }
    let mut effects = rig.all_effects();
    effects.extend(extra.iter().cloned());
    let eval = EvalOptions {
        method: args.solver.map(|s| match s {
            SolverArg::Exact => SolverMethod::Exact,
            SolverArg::Simplex => SolverMethod::Simplex,
        }),
        ..Default::default()
    };
    let title = if rig.file.name.is_empty() {
        args.input.display().to_string()
    } else {
        rig.file.name.clone()
    };
    let note = format!(
        "static TE of {} ({}); effects: {}",
        title,
        model.compliance.describe(),
        if effects.is_empty() {
            "none".to_string()
        } else {
            effects
                .iter()
                .map(|e| e.name())
                .collect::<Vec<_>>()
                .join(" ")
        }
    );
    let ropts = ReportOptions {
        svg: !args.no_plots,
        png: !args.no_plots && !args.no_png,
        tables: true,
    };
    let t0 = std::time::Instant::now();
    let bar = indicatif::ProgressBar::new(torques.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} torques {elapsed_precise}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let results: Vec<Result<(Summary, Vec<PathBuf>), String>> = torques
        .par_iter()
        .map(|&t| {
            let r = model
                .evaluate(t, &effects, &eval)
                .map_err(|e| format!("{} N m: {e}", crate::limits::num(t)))?;
            let files =
                report::write_run(&r, out, &title, &note, ropts).map_err(|e| e.to_string())?;
            bar.inc(1);
            Ok((Summary::of(&r), files))
        })
        .collect();
    bar.finish_and_clear();
    let mut rows = Vec::new();
    for r in results {
        let (s, _) = r.map_err(|e| CliError::new(format!("error: {e}")))?;
        rows.push(s);
    }
    rows.sort_by(|a, b| a.torque_nm.total_cmp(&b.torque_nm));
    let wall = t0.elapsed().as_secs_f64();
    if rows.len() > 1 {
        crate::fsio::write_file(
            &out.join("ste-sweep.csv"),
            report::sweep_table(&rows).as_bytes(),
        )?;
        if !args.no_plots {
            let fig = report::sweep_figure(&rows, &title);
            crate::plot::write_svg(&fig, &out.join("ste-sweep.svg"))?;
            if !args.no_png {
                crate::plot::write_png(&fig, &out.join("ste-sweep.png"))?;
            }
        }
    }
    if args.write_compliance {
        let files = compliance::write_analytic_files(&rig, out, 7, 5)
            .map_err(|e| CliError::new(format!("error: {e}")))?;
        for f in files {
            println!("wrote {}", set.shown(&f).display());
        }
    }
    let summary = serde_json::json!({
        "format": "gearfe-ste-summary/1",
        "rig": args.input.display().to_string(),
        "name": rig.file.name,
        "compliance": model.compliance.describe(),
        "positions_per_mesh": model.positions_per_mesh,
        "face_slices": model.face_slices,
        "pinion_revs_per_period": rig.geometry.basic_period_pinion_revs(),
        "contact_ratio": rig.geometry.contact_ratio,
        "effects": effects,
        "warnings": model.warnings,
        "wall_seconds": wall,
        "runs": rows,
    });
    crate::fsio::write_file(
        &out.join("ste-summary.json"),
        serde_json::to_string_pretty(&summary)
            .unwrap_or_default()
            .as_bytes(),
    )?;
    set.commit()?;
    println!(
        "{title}: {} positions per mesh, {} face slices, contact ratio {:.4}, basic period {} pinion rev(s)",
        model.positions_per_mesh,
        model.face_slices,
        rig.geometry.contact_ratio,
        rig.geometry.basic_period_pinion_revs()
    );
    println!("compliance: {}", model.compliance.describe());
    println!(
        "{:>9} {:>14} {:>11} {:>9} {:>20} {:>20} {:>9}",
        "torque", "mean k", "TE p-p", "TE p-p", "mesh h1", "mesh h2", "time"
    );
    println!(
        "{:>9} {:>14} {:>11} {:>9} {:>20} {:>20} {:>9}",
        "[N m]", "[N/m]", "[arcsec]", "[um]", "[arcsec] [dB]", "[arcsec] [dB]", "[ms]"
    );
    for r in &rows {
        println!(
            "{:>9.2} {:>14.4e} {:>11.3} {:>9.4} {:>11.3} {:>8.2} {:>11.3} {:>8.2} {:>9.1}",
            r.torque_nm,
            r.mean_mesh_stiffness_n_per_m,
            r.te_pp_arcsec,
            r.te_pp_um,
            r.mesh_harmonics_arcsec[0],
            r.mesh_harmonics_db[0],
            r.mesh_harmonics_arcsec[1],
            r.mesh_harmonics_db[1],
            r.solve_seconds * 1e3
        );
    }
    println!(
        "{} run(s) in {:.3} s; outputs in {}",
        rows.len(),
        wall,
        final_out.display()
    );
    Ok(Outcome::Success)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_is_inclusive_and_validated() {
        assert_eq!(
            parse_sweep("20:70:10").unwrap(),
            vec![20.0, 30.0, 40.0, 50.0, 60.0, 70.0]
        );
        assert!(parse_sweep("70:20:10").is_err());
        assert!(parse_sweep("20:70").is_err());
        assert!(parse_sweep("a:b:c").is_err());
    }
}
