//! `gearfe diagnose`: calibrate, try every effect of the vocabulary, rank by error reduction,
//! write `diagnosis/1` JSON and a Markdown report with figures (docs/DIAGNOSIS.md).

use super::compare::{err, parse_with, setup, uncertain_list};
use super::{CliError, Outcome};
use crate::compare::diagnose::{diagnose, Options};
use crate::compare::report;
use crate::gear::EffectKind;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct DiagnoseArgs {
    /// Rig file (gearfe-rig/1, docs/RIG.md).
    pub rig: PathBuf,
    /// Measured TE records (te-record/1), fitted together.
    #[arg(required = true)]
    pub records: Vec<PathBuf>,
    /// Uncertain globals calibrated on the baseline (comma list: mesh_stiffness_scale,
    /// mesh_damping, none).
    #[arg(long, default_value = "mesh_stiffness_scale")]
    pub uncertain: String,
    /// Add an effect to the model for good before diagnosing, NAME=key=value,... (repeatable).
    #[arg(long = "with", value_name = "EFFECT")]
    pub with: Vec<String>,
    /// Only try these effects (comma list of vocabulary names).
    #[arg(long)]
    pub only: Option<String>,
    /// 12-DOF dynamic parameter set (gearfe-dte/1) for records with a speed.
    #[arg(long)]
    pub dynamic: Option<PathBuf>,
    /// Model grid points per mesh cycle (default: the first record's resolution).
    #[arg(long)]
    pub positions_per_mesh: Option<usize>,
    /// Output folder, replaced as a whole (default: out/diagnose/<first record's name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(a: &DiagnoseArgs) -> Result<Outcome, CliError> {
    let first = a.records.first().unwrap_or(&a.rig);
    let set = crate::fsio::OutputSet::for_command(a.out.as_deref(), "diagnose", first)?;
    let final_out = set.final_dir().to_path_buf();
    let out = set.dir();
    let extra = parse_with(&a.with)?;
    let (s, cases) = setup(
        &a.rig,
        &a.records,
        &extra,
        a.dynamic.as_deref(),
        a.positions_per_mesh,
    )?;
    let only = match &a.only {
        Some(list) => Some(
            list.split(',')
                .map(|n| {
                    EffectKind::from_name(n.trim())
                        .ok_or_else(|| err(format!("--only: unknown effect `{}`", n.trim())))
                })
                .collect::<Result<Vec<_>, _>>()?,
        ),
        None => None,
    };
    let opts = Options {
        uncertain: uncertain_list(&a.uncertain),
        only,
    };
    let pb = indicatif::ProgressBar::new(crate::compare::diagnose::TRIED.len() as u64);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} fitting {msg} {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let d = diagnose(&s, &cases, &opts, &|i, n, name| {
        pb.set_length(n as u64);
        pb.set_position(i as u64);
        pb.set_message(name.to_string());
    })
    .map_err(err)?;
    pb.finish_and_clear();
    let json = report::diagnosis_json(&s, &cases, &d);
    crate::fsio::write_file(
        &out.join("diagnosis.json"),
        serde_json::to_string_pretty(&json).map_err(err)?.as_bytes(),
    )?;
    let top_preds: Vec<Vec<f64>> = d
        .best
        .or(if d.candidates.is_empty() {
            None
        } else {
            Some(0)
        })
        .map(|i| d.candidates[i].predictions.clone())
        .unwrap_or_default();
    let top_label = d
        .best
        .or(if d.candidates.is_empty() {
            None
        } else {
            Some(0)
        })
        .map(|i| format!("model + {}", d.candidates[i].kind.name()))
        .unwrap_or_default();
    let mut labels: Vec<(&str, &[Vec<f64>])> = vec![("baseline model", &d.baseline_predictions)];
    if !top_preds.is_empty() {
        labels.push((top_label.as_str(), &top_preds));
    }
    let figs = [
        (
            "diagnosis-traces.svg",
            report::traces_figure(&s, &cases, &labels),
        ),
        (
            "diagnosis-spectra.svg",
            report::spectra_figure(&s, &cases, &labels),
        ),
        ("diagnosis-ranking.svg", report::ranking_figure(&d)),
    ];
    for (name, f) in &figs {
        crate::plot::write_svg(f, &out.join(name))?;
    }
    let names: Vec<&str> = figs.iter().map(|(n, _)| *n).collect();
    let md = report::diagnosis_markdown(&s, &cases, &d, &names);
    crate::fsio::write_file(&out.join("diagnosis.md"), md.as_bytes())?;
    set.commit()?;
    println!(
        "calibrated mesh stiffness scale {:.4}; baseline RMS error {:.3} arcsec ({} records, {:.1} s)",
        d.calibrated.mesh_stiffness_scale,
        d.baseline_rms_arcsec,
        cases.len(),
        d.seconds
    );
    println!(
        "{:>4} {:<22} {:>9} {:>10}  evidence",
        "rank", "effect", "reduction", "RMS after"
    );
    for (i, c) in d.candidates.iter().enumerate() {
        println!(
            "{:>4} {:<22} {:>9.3} {:>10.3}  {}",
            i + 1,
            c.kind.name(),
            c.reduction,
            c.rms_residual_arcsec,
            c.evidence
        );
    }
    println!("best: {}", d.best_name());
    if let Some(i) = d.best {
        if let Some(e) = &d.candidates[i].effect {
            println!("add it for good: --with {}", e.to_with_spec());
        }
    }
    println!("outputs in {}", final_out.display());
    Ok(Outcome::Success)
}
