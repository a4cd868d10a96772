//! `gearfe te-from-edges`: encoder edges (and a swap pair) to TE records, method comparison,
//! combined encoder error.

use super::{CliError, Outcome};
use crate::dsp::{db, rms_about_mean};
use crate::formats::encoder_edges::EncoderEdges;
use crate::formats::te_record::TeRecord;
use crate::plot::Figure;
use crate::signal::demod::{te_by_demodulation, DemodOptions};
use crate::signal::figures::{self, Curve};
use crate::signal::spectra::{order_spectrum, remove_low_orders};
use crate::signal::swap::{analyse_swap, SwapAnalysis};
use crate::signal::{plan_grid, rms_diff, te_by_timing, Interp, Method, Shaft, TeOptions, TeTrace};
use clap::{Args, ValueEnum};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    Timing,
    Hilbert,
    Zoom,
    All,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum InterpArg {
    Cubic,
    Linear,
}

/// Which plot files to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlotArg {
    Svg,
    Png,
    Both,
    None,
}

#[derive(Args, Debug)]
pub struct TeFromEdgesArgs {
    /// Encoder edges (encoder-edges/1).
    pub input: PathBuf,
    /// The swap partner: the same run with the encoders exchanged.
    #[arg(long)]
    pub swap: Option<PathBuf>,
    /// How to turn edges into TE.
    #[arg(long, value_enum, default_value = "timing")]
    pub method: MethodArg,
    /// Output folder, replaced as a whole (default: out/te-from-edges/<edges file name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Samples per pinion revolution of the output records.
    #[arg(long, default_value_t = 1024)]
    pub samples_per_rev: usize,
    /// Interpolation of edge times and angles.
    #[arg(long, value_enum, default_value = "cubic")]
    pub interp: InterpArg,
    /// Divided carrier for demodulation [cycles per shaft revolution] (thesis: 225, also 900).
    #[arg(long, default_value_t = 225)]
    pub carrier_per_rev: u32,
    /// Demodulation sample rate as a multiple of the carrier.
    #[arg(long, default_value_t = 16.0)]
    pub oversample: f64,
    /// Pinion revolutions left unused at each record end (default 0 for timing, 0.1 otherwise).
    #[arg(long)]
    pub margin_revs: Option<f64>,
    /// Plot files to write.
    #[arg(long, value_enum, default_value = "svg")]
    pub plots: PlotArg,
}

/// Write a figure as SVG and/or PNG: `dir/name.svg`, `dir/name.png`.
pub(crate) fn write_figure(
    fig: &Figure,
    dir: &Path,
    name: &str,
    mode: PlotArg,
    written: &mut Vec<PathBuf>,
) -> Result<(), CliError> {
    if matches!(mode, PlotArg::Svg | PlotArg::Both) {
        let p = dir.join(format!("{name}.svg"));
        crate::plot::write_svg(fig, &p)?;
        written.push(p);
    }
    if matches!(mode, PlotArg::Png | PlotArg::Both) {
        let p = dir.join(format!("{name}.png"));
        crate::plot::write_png(fig, &p)?;
        written.push(p);
    }
    Ok(())
}

pub(crate) fn write_text(
    path: PathBuf,
    text: &str,
    written: &mut Vec<PathBuf>,
) -> Result<(), CliError> {
    crate::fsio::write_file(&path, text.as_bytes())?;
    written.push(path);
    Ok(())
}

pub(crate) fn stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "record".into())
}

fn sig(e: crate::signal::SignalError, file: &Path) -> CliError {
    CliError::new(format!("error: {}: {e}", file.display()))
}

fn methods(m: MethodArg) -> Vec<Method> {
    match m {
        MethodArg::Timing => vec![Method::Timing],
        MethodArg::Hilbert => vec![Method::Hilbert],
        MethodArg::Zoom => vec![Method::Zoom],
        MethodArg::All => vec![Method::Timing, Method::Hilbert, Method::Zoom],
    }
}

fn trace(
    e: &EncoderEdges,
    grid: &crate::signal::AngleGrid,
    m: Method,
    demod: &DemodOptions,
    rule: Interp,
) -> Result<TeTrace, crate::signal::SignalError> {
    match m {
        Method::Timing => te_by_timing(e, grid, rule),
        _ => te_by_demodulation(e, grid, m, demod, rule),
    }
}

/// Low-passed copy (orders above `band` removed) for in-band comparisons.
fn in_band(rec: &TeRecord, band: f64) -> Vec<f64> {
    match remove_low_orders(rec, Shaft::Pinion, band) {
        Ok(hp) => rec
            .te_arcsec
            .iter()
            .zip(&hp.te_arcsec)
            .map(|(a, b)| a - b)
            .collect(),
        Err(_) => rec.te_arcsec.clone(),
    }
}

fn mesh1(rec: &TeRecord) -> f64 {
    order_spectrum(rec, Shaft::Pinion)
        .ok()
        .and_then(|s| s.at(rec.pinion_teeth as f64).map(|l| l.amplitude))
        .unwrap_or(f64::NAN)
}

pub fn run(args: &TeFromEdgesArgs) -> Result<Outcome, CliError> {
    let set =
        crate::fsio::OutputSet::for_command(args.out.as_deref(), "te-from-edges", &args.input)?;
    let final_out = set.final_dir().to_path_buf();
    let first = EncoderEdges::read(&args.input)?;
    let second = match &args.swap {
        Some(p) => Some(EncoderEdges::read(p)?),
        None => None,
    };
    let ms = methods(args.method);
    let demodulating = ms.iter().any(|m| *m != Method::Timing);
    let opts = TeOptions {
        samples_per_rev: args.samples_per_rev,
        interp: match args.interp {
            InterpArg::Cubic => Interp::Cubic,
            InterpArg::Linear => Interp::Linear,
        },
        margin_revs: args
            .margin_revs
            .unwrap_or(if demodulating { 0.1 } else { 0.0 }),
    };
    let demod = DemodOptions {
        carrier_per_rev: args.carrier_per_rev,
        oversample: args.oversample,
        ..DemodOptions::default()
    };
    let mut files: Vec<&EncoderEdges> = vec![&first];
    if let Some(s) = &second {
        files.push(s);
    }
    let (grid, mut warnings) = plan_grid(&files, &opts).map_err(|e| sig(e, &args.input))?;
    let out = set.dir();
    let mut written = Vec::new();
    let mut report = String::new();
    let _ = writeln!(
        report,
        "te-from-edges: {} ({}:{} teeth, {}/{} lines/rev, {} Hz, {} N m, encoders {})",
        args.input.display(),
        first.pinion_teeth,
        first.gear_teeth,
        first.lines_input,
        first.lines_output,
        first.pinion_speed_hz,
        first.pinion_torque_nm,
        encoders(&first)
    );
    let _ = writeln!(
        report,
        "grid: {} pinion rev ({} basic period(s) of {} rev) from {:.4} rad, {} samples/rev",
        grid.revs(),
        grid.revs() / grid.basic_period_revs.max(1),
        grid.basic_period_revs,
        grid.angle(0),
        grid.samples_per_rev
    );

    // TE of the first file by each method.
    let s1 = stem(&args.input);
    let mut traces: Vec<TeTrace> = Vec::new();
    for &m in &ms {
        let t = trace(&first, &grid, m, &demod, opts.interp).map_err(|e| sig(e, &args.input))?;
        let rec = t.to_record(&first);
        let p = out.join(format!("{s1}-te-{}.csv", m.as_str()));
        rec.write(&p)?;
        written.push(p);
        traces.push(t);
    }
    let band = demod.band_pinion_orders(first.pinion_teeth, first.gear_teeth);
    let _ = writeln!(
        report,
        "\n{:<8} {:>10} {:>14} {:>16} {:>16}",
        "method", "RMS", "mesh harmonic", "RMS vs timing", "in-band vs timing"
    );
    let _ = writeln!(
        report,
        "{:<8} {:>10} {:>14} {:>16} {:>16}",
        "",
        "[arcsec]",
        "1 [arcsec]",
        "[arcsec]",
        format!("<= {band:.0} [arcsec]")
    );
    let mut table = String::from(
        "method,rms_arcsec,mesh1_amplitude_arcsec,rms_diff_vs_timing_arcsec,in_band_rms_diff_vs_timing_arcsec,band_pinion_orders\n",
    );
    let timing = traces.iter().find(|t| t.method == Method::Timing);
    let timing_rec = timing.map(|t| t.to_record(&first));
    for t in &traces {
        let rec = t.to_record(&first);
        let (d, db_) = match (&timing, &timing_rec) {
            (Some(tt), Some(tr)) if t.method != Method::Timing => (
                rms_diff(&t.te_arcsec, &tt.te_arcsec),
                rms_diff(&in_band(&rec, band), &in_band(tr, band)),
            ),
            _ => (f64::NAN, f64::NAN),
        };
        let rms = rms_about_mean(&t.te_arcsec);
        let m1 = mesh1(&rec);
        let fmt = |v: f64| {
            if v.is_nan() {
                "-".to_string()
            } else {
                format!("{v:.4}")
            }
        };
        let _ = writeln!(
            report,
            "{:<8} {:>10.4} {:>14.4} {:>16} {:>16}",
            t.method.as_str(),
            rms,
            m1,
            fmt(d),
            fmt(db_)
        );
        let _ = writeln!(
            table,
            "{},{rms:.6},{m1:.6},{},{},{band}",
            t.method.as_str(),
            if d.is_nan() {
                String::new()
            } else {
                format!("{d:.6}")
            },
            if db_.is_nan() {
                String::new()
            } else {
                format!("{db_:.6}")
            }
        );
    }
    write_text(out.join(format!("{s1}-methods.csv")), &table, &mut written)?;

    // Plots of the first file.
    let angles = grid.angles();
    let curves: Vec<Curve> = traces
        .iter()
        .map(|t| Curve {
            label: t.method.as_str(),
            angle_rad: &angles,
            te_arcsec: &t.te_arcsec,
        })
        .collect();
    if let Some(tt) = timing.filter(|_| traces.len() > 1) {
        let fig = figures::methods_figure(first.pinion_teeth, &curves, &tt.te_arcsec);
        write_figure(
            &fig,
            out,
            &format!("{s1}-methods"),
            args.plots,
            &mut written,
        )?;
    }
    let primary = &traces[0];
    let prec = primary.to_record(&first);
    if let Ok(spec) = order_spectrum(&prec, Shaft::Pinion) {
        let max_order = (4 * first.pinion_teeth) as f64;
        let fig = Figure::new(vec![
            figures::te_panel(
                &format!(
                    "TE from edges ({}), encoders {}",
                    primary.method.as_str(),
                    encoders(&first)
                ),
                first.pinion_teeth,
                &curves[..1],
            ),
            figures::spectrum_panel("order spectrum", &spec, first.pinion_teeth, max_order),
        ]);
        write_figure(&fig, out, &format!("{s1}-te"), args.plots, &mut written)?;
    }

    // Swap pair.
    if let (Some(second), Some(sp)) = (&second, &args.swap) {
        let s2 = stem(sp);
        for (i, &m) in ms.iter().enumerate() {
            let t2 = trace(second, &grid, m, &demod, opts.interp).map_err(|e| sig(e, sp))?;
            let r2 = t2.to_record(second);
            let p = out.join(format!("{s2}-te-{}.csv", m.as_str()));
            r2.write(&p)?;
            written.push(p);
            let sw = analyse_swap(&first, &traces[i], second, &t2)
                .map_err(|e| CliError::new(format!("error: {e}")))?;
            warnings.extend(sw.warnings.iter().cloned());
            let mut true_rec = prec.clone();
            true_rec.te_arcsec = sw.true_te_arcsec.clone();
            true_rec.encoders = None;
            true_rec.note = Some(format!(
                "{} TE: mean of the swap pair {} and {} ({})",
                if sw.true_te_exact {
                    "true"
                } else {
                    "approximate"
                },
                args.input.display(),
                sp.display(),
                m.as_str()
            ));
            let p = out.join(format!("true-te-{}.csv", m.as_str()));
            true_rec.write(&p)?;
            written.push(p);
            write_text(
                out.join(format!("combined-error-{}.csv", m.as_str())),
                &combined_waves_csv(&sw),
                &mut written,
            )?;
            write_text(
                out.join(format!("combined-harmonics-{}.csv", m.as_str())),
                &combined_harmonics_csv(&sw),
                &mut written,
            )?;
            if i == 0 {
                report.push_str(&swap_report(&sw, sp, m));
                let fig = figures::swap_raw_figure(
                    first.pinion_teeth,
                    &angles,
                    (&encoders(&first), &traces[i].te_arcsec),
                    (&encoders(second), &t2.te_arcsec),
                );
                write_figure(&fig, out, "swap-raw", args.plots, &mut written)?;
                let fig = figures::swap_processed_figure(first.pinion_teeth, &sw);
                write_figure(&fig, out, "swap-processed", args.plots, &mut written)?;
                let fig = figures::combined_figure(&sw);
                write_figure(&fig, out, "combined-error", args.plots, &mut written)?;
            }
        }
    }
    for w in &warnings {
        let _ = writeln!(report, "warning: {w}");
    }
    let _ = writeln!(
        report,
        "\nwrote {} file(s) to {}",
        written.len(),
        final_out.display()
    );
    print!("{report}");
    write_text(out.join(format!("{s1}-summary.txt")), &report, &mut written)?;
    set.commit()?;
    Ok(Outcome::Success)
}

fn encoders(e: &EncoderEdges) -> String {
    match (&e.encoder_input, &e.encoder_output) {
        (Some(a), Some(b)) => format!("{a}/{b}"),
        _ => "unnamed".into(),
    }
}

fn swap_report(sw: &SwapAnalysis, other: &Path, m: Method) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nswap pair with {} ({}): combined encoder error {} (TE21 - TE12) / 2",
        other.display(),
        m.as_str(),
        sw.label()
    );
    let _ = writeln!(
        s,
        "removed initial phase error: offset {:.3} arcsec, slope {:.4} arcsec/rev; gear index offset {:.1} arcsec",
        sw.initial_offset_arcsec, sw.initial_slope_arcsec_per_rev, sw.index_offset_arcsec
    );
    if !sw.true_te_exact {
        let _ = writeln!(
            s,
            "ratio is not 1:1: the mean of the pair still holds the encoders' summed error; combined error separated per shaft by synchronous averaging"
        );
    }
    let _ = write!(
        s,
        "{:>6} {:>12} {:>10} {:>8}",
        "order", "amplitude", "phase", "level"
    );
    for e in &sw.estimates {
        if sw.estimates.len() > 1 {
            let _ = write!(s, " {:>18}", format!("{} shaft", e.shaft.as_str()));
        }
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:>6} {:>12} {:>10} {:>8}",
        "", "[arcsec]", "[rad]", "[dB]"
    );
    for h in top_orders(sw) {
        let _ = write!(
            s,
            "{:>6} {:>12.4} {:>10.4} {:>8.2}",
            h.order,
            h.amplitude_arcsec,
            h.phase_rad,
            db(h.amplitude_arcsec, 1.0)
        );
        if sw.estimates.len() > 1 {
            for e in &sw.estimates {
                match e.harmonics.get(h.order as usize - 1) {
                    Some(x) if x.separable => {
                        let _ = write!(s, " {:>9.4} {:>8.4}", x.amplitude_arcsec, x.phase_rad);
                    }
                    Some(_) => {
                        let _ = write!(s, " {:>18}", "not separable");
                    }
                    None => {
                        let _ = write!(s, " {:>18}", "-");
                    }
                }
            }
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "bound on one encoder's error (eqs. 5.14-5.16): RMS <= {:.3} arcsec, peak <= {:.3} arcsec",
        sw.rms_bound_arcsec, sw.peak_bound_arcsec
    );
    s
}

/// Orders 1-5 and the five largest separable harmonics above 5 (like thesis table 5.1).
fn top_orders(sw: &SwapAnalysis) -> Vec<crate::signal::swap::Harmonic> {
    let mut v: Vec<_> = sw.fused.iter().take(5).copied().collect();
    let mut rest: Vec<_> = sw
        .fused
        .iter()
        .skip(5)
        .filter(|h| h.separable)
        .copied()
        .collect();
    rest.sort_by(|a, b| b.amplitude_arcsec.total_cmp(&a.amplitude_arcsec));
    rest.truncate(5);
    rest.sort_by_key(|h| h.order);
    v.extend(rest);
    v
}

fn combined_waves_csv(sw: &SwapAnalysis) -> String {
    let mut s = String::from("# combined encoder error ");
    s.push_str(&sw.label());
    s.push_str(" over one encoder revolution\nencoder_angle_rad");
    for e in &sw.estimates {
        let _ = write!(s, ",{}_shaft_error_arcsec", e.shaft.as_str());
    }
    s.push_str(",fused_error_arcsec\n");
    for i in 0..sw.fused_angle_rad.len() {
        let _ = write!(s, "{:.9}", sw.fused_angle_rad[i]);
        for e in &sw.estimates {
            let _ = write!(s, ",{:.6}", e.error_arcsec[i]);
        }
        let _ = writeln!(s, ",{:.6}", sw.fused_error_arcsec[i]);
    }
    s
}

fn combined_harmonics_csv(sw: &SwapAnalysis) -> String {
    let mut s = format!(
        "# combined encoder error {} harmonics: amplitude [arcsec], phase [rad] of A cos(k theta + phase), theta from the encoder index\n# rms_bound_arcsec = {:.6}\n# peak_bound_arcsec = {:.6}\norder,amplitude_arcsec,phase_rad,level_db,separable",
        sw.label(),
        sw.rms_bound_arcsec,
        sw.peak_bound_arcsec
    );
    for e in &sw.estimates {
        let n = e.shaft.as_str();
        let _ = write!(s, ",{n}_amplitude_arcsec,{n}_phase_rad,{n}_separable");
    }
    s.push('\n');
    for (i, h) in sw.fused.iter().enumerate() {
        let _ = write!(
            s,
            "{},{:.6},{:.6},{:.3},{}",
            h.order,
            h.amplitude_arcsec,
            h.phase_rad,
            db(h.amplitude_arcsec, 1.0),
            h.separable
        );
        for e in &sw.estimates {
            match e.harmonics.get(i) {
                Some(x) => {
                    let _ = write!(
                        s,
                        ",{:.6},{:.6},{}",
                        x.amplitude_arcsec, x.phase_rad, x.separable
                    );
                }
                None => s.push_str(",,,"),
            }
        }
        s.push('\n');
    }
    s
}
