//! `gearfe compare`: the model at each record's conditions against the measured TE, side by
//! side (traces over the basic mesh period, order spectra, residual, RMS error, band table with
//! pass/fail against the tolerances of docs/DIAGNOSIS.md). With `--with`, before/after.

use super::{CliError, Outcome};
use crate::compare::diagnose::calibrate;
use crate::compare::{report, residual, Calibration, Case, Setup};
use crate::gear::dynamic::params::DynParams;
use crate::gear::{Effect, Rig};
use clap::Args;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Rig file (gearfe-rig/1, docs/RIG.md).
    pub rig: PathBuf,
    /// Measured TE records (te-record/1).
    #[arg(required = true)]
    pub records: Vec<PathBuf>,
    /// Add an effect to the model for good, NAME=key=value,... (repeatable).
    #[arg(long = "with", value_name = "EFFECT")]
    pub with: Vec<String>,
    /// Uncertain globals calibrated first (comma list: mesh_stiffness_scale, mesh_damping,
    /// none).
    #[arg(long, default_value = "mesh_stiffness_scale")]
    pub uncertain: String,
    /// 12-DOF dynamic parameter set (gearfe-dte/1) for records with a speed.
    #[arg(long)]
    pub dynamic: Option<PathBuf>,
    /// Model grid points per mesh cycle (default: the first record's resolution).
    #[arg(long)]
    pub positions_per_mesh: Option<usize>,
    /// Output folder, replaced as a whole (default: out/compare/<first record's name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub(crate) fn err(e: impl std::fmt::Display) -> CliError {
    CliError::new(format!("error: {e}"))
}

pub(crate) fn parse_with(list: &[String]) -> Result<Vec<Effect>, CliError> {
    list.iter()
        .map(|w| Effect::parse_with(w).map_err(|e| err(format!("--with {w}: {e}"))))
        .collect()
}

pub(crate) fn uncertain_list(s: &str) -> Vec<String> {
    s.split(',')
        .map(|x| x.trim().to_string())
        .filter(|x| !x.is_empty())
        .collect()
}

/// Load rig, optional dynamic set and records into a setup with `extra` effects.
pub(crate) fn setup(
    rig_path: &Path,
    records: &[PathBuf],
    extra: &[Effect],
    dynamic: Option<&Path>,
    npm: Option<usize>,
) -> Result<(Setup, Vec<Case>), CliError> {
    let rig = Rig::load(rig_path).map_err(err)?;
    let dynp = match dynamic {
        Some(p) => Some(DynParams::read(p).map_err(err)?),
        None => None,
    };
    let npm = match npm {
        Some(n) => n,
        None => {
            let first = records.first().ok_or_else(|| err("no records given"))?;
            let (rec, _) = crate::formats::te_record::TeRecord::read(first).map_err(err)?;
            Setup::grid_for(&rec)
        }
    };
    let s = Setup::new(rig, extra, dynp, npm).map_err(err)?;
    let cases: Vec<Case> = records
        .iter()
        .map(|p| s.load_case(p))
        .collect::<Result<_, _>>()
        .map_err(err)?;
    for c in &cases {
        for w in &c.warnings {
            eprintln!("warning: {w}");
        }
    }
    Ok((s, cases))
}

struct Side {
    cal: Calibration,
    models: Vec<Vec<f64>>,
    rms: Vec<f64>,
    total: f64,
    bands: Vec<report::BandRow>,
}

fn side(s: &Setup, cases: &[Case], uncertain: &[String]) -> Result<Side, CliError> {
    let cal = calibrate(s, cases, &[], uncertain).map_err(err)?;
    let models: Vec<Vec<f64>> = cases
        .iter()
        .map(|c| s.predict(c, &[], &cal))
        .collect::<Result<_, _>>()
        .map_err(err)?;
    let res: Vec<Vec<f64>> = cases
        .iter()
        .zip(&models)
        .map(|(c, m)| residual(c, m))
        .collect();
    let rms = res.iter().map(|r| s.error_ms(r).sqrt()).collect();
    let total = s.error_rms(&res);
    let bands = report::band_table(s, cases, &models);
    Ok(Side {
        cal,
        models,
        rms,
        total,
        bands,
    })
}

pub fn run(a: &CompareArgs) -> Result<Outcome, CliError> {
    let first = a.records.first().unwrap_or(&a.rig);
    let set = crate::fsio::OutputSet::for_command(a.out.as_deref(), "compare", first)?;
    let final_out = set.final_dir().to_path_buf();
    let out = set.dir();
    let extra = parse_with(&a.with)?;
    let unc = uncertain_list(&a.uncertain);
    let (s0, cases) = setup(
        &a.rig,
        &a.records,
        &[],
        a.dynamic.as_deref(),
        a.positions_per_mesh,
    )?;
    let before = side(&s0, &cases, &unc)?;
    let after_setup = if extra.is_empty() {
        None
    } else {
        let (s1, _) = setup(
            &a.rig,
            &a.records[..1],
            &extra,
            a.dynamic.as_deref(),
            Some(s0.npm),
        )?;
        Some(s1)
    };
    let after = match &after_setup {
        Some(s1) => Some(side(s1, &cases, &unc)?),
        None => None,
    };
    let mut md = String::new();
    let _ = writeln!(md, "# Model vs measurement: `{}`\n", s0.rig.file.name);
    let _ = writeln!(
        md,
        "RMS of (measured - model), means removed, encoder allowance {:?} arcsec at shaft orders \
         1-3 (docs/DIAGNOSIS.md). Calibrated: mesh stiffness scale {:.4}{}.\n",
        s0.allowance,
        before.cal.mesh_stiffness_scale,
        after
            .as_ref()
            .map(|x| format!(" (with the effects: {:.4})", x.cal.mesh_stiffness_scale))
            .unwrap_or_default()
    );
    let withs: Vec<String> = extra.iter().map(|e| e.to_with_spec()).collect();
    let _ = writeln!(
        md,
        "| record | torque [N m] | speed [Hz] | RMS error, model [arcsec] |{}\n|---|---|---|---|{}",
        if after.is_some() {
            " RMS error, model + effects [arcsec] | change |"
        } else {
            ""
        },
        if after.is_some() { "---|---|" } else { "" }
    );
    println!(
        "{:<36} {:>8} {:>7} {:>12}{}",
        "record",
        "T [N m]",
        "f [Hz]",
        "RMS before",
        if after.is_some() {
            format!(" {:>12} {:>8}", "RMS after", "change")
        } else {
            String::new()
        }
    );
    for (i, c) in cases.iter().enumerate() {
        let b = before.rms[i];
        let extra_col = after.as_ref().map(|x| {
            let v = x.rms[i];
            (v, if b > 0.0 { 100.0 * (v / b - 1.0) } else { 0.0 })
        });
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.3} |{}",
            c.name,
            c.torque_nm,
            c.speed_hz,
            b,
            extra_col
                .map(|(v, p)| format!(" {v:.3} | {p:+.1} % |"))
                .unwrap_or_default()
        );
        println!(
            "{:<36} {:>8} {:>7} {:>12.3}{}",
            c.name,
            c.torque_nm,
            c.speed_hz,
            b,
            extra_col
                .map(|(v, p)| format!(" {v:>12.3} {p:>+7.1}%"))
                .unwrap_or_default()
        );
    }
    println!(
        "all records: RMS error {:.3} arcsec{}",
        before.total,
        match &after {
            Some(x) => format!(
                " -> {:.3} arcsec with {} ({:+.1} %)",
                x.total,
                withs.join(" "),
                100.0 * (x.total / before.total.max(1e-300) - 1.0)
            ),
            None => String::new(),
        }
    );
    let final_side = after.as_ref().unwrap_or(&before);
    let _ = writeln!(
        md,
        "\nAll records: {:.3} arcsec{}\n\n## Bands{}\n",
        before.total,
        after
            .as_ref()
            .map(|x| format!(" -> {:.3} arcsec with `{}`", x.total, withs.join(" ")))
            .unwrap_or_default(),
        if after.is_some() {
            " (model + effects)"
        } else {
            ""
        }
    );
    md.push_str(&report::bands_markdown(&final_side.bands));
    if after.is_some() {
        let _ = writeln!(md, "\n### Bands of the model without the effects\n");
        md.push_str(&report::bands_markdown(&before.bands));
    }
    println!(
        "\n{:<20} {:>10} {:>10} {:>10} {:>10}",
        "band", "measured", "model", "residual", "tolerance"
    );
    for b in &final_side.bands {
        println!(
            "{:<20} {:>10.3} {:>10.3} {:>10.3} {:>10.3} {}",
            b.band,
            b.measured_arcsec,
            b.model_arcsec,
            b.residual_arcsec,
            b.tolerance_arcsec,
            if b.fails { "FAILS" } else { "ok" }
        );
    }
    let mut labels: Vec<(&str, &[Vec<f64>])> = vec![("model", &before.models)];
    if let Some(x) = &after {
        labels.push(("model + effects", &x.models));
    }
    let traces = report::traces_figure(&s0, &cases, &labels);
    let spectra = report::spectra_figure(&s0, &cases, &labels);
    crate::plot::write_svg(&traces, &out.join("compare-traces.svg"))?;
    crate::plot::write_svg(&spectra, &out.join("compare-spectra.svg"))?;
    let _ = writeln!(
        md,
        "\n![traces](compare-traces.svg)\n\n![spectra](compare-spectra.svg)\n"
    );
    crate::fsio::write_file(&out.join("compare.md"), md.as_bytes())?;
    let json = serde_json::json!({
        "format": "gearfe-compare/1",
        "records": cases.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        "with": withs,
        "calibrated": before.cal,
        "rms_residual_arcsec": before.total,
        "rms_residual_per_record_arcsec": before.rms,
        "with_effects": after.as_ref().map(|x| serde_json::json!({
            "calibrated": x.cal,
            "rms_residual_arcsec": x.total,
            "rms_residual_per_record_arcsec": x.rms,
        })),
        "bands": final_side.bands,
    });
    crate::fsio::write_file(
        &out.join("compare.json"),
        serde_json::to_string_pretty(&json).map_err(err)?.as_bytes(),
    )?;
    set.commit()?;
    println!("outputs in {}", final_out.display());
    if final_side.bands.iter().any(|b| b.fails) {
        Ok(Outcome::ChecksFailed)
    } else {
        Ok(Outcome::Success)
    }
}
