//! `gearfe spectrum`: order spectrum, synchronous averages, spectral bands, noise floor and
//! tooth-mesh demodulation of a TE record.

use super::te_from_edges::{stem, write_figure, write_text, PlotArg};
use super::{CliError, Outcome};
use crate::dsp::db;
use crate::formats::te_record::TeRecord;
use crate::plot::Figure;
use crate::signal::figures::{self, Curve};
use crate::signal::spectra::{
    basic_period_average, mesh_demodulation, order_spectrum, remove_low_orders, spectral_bands,
    synchronous_average, BandOptions, NoiseMethod,
};
use crate::signal::Shaft;
use clap::{Args, ValueEnum};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShaftArg {
    Pinion,
    Gear,
}

#[derive(Args, Debug)]
pub struct SpectrumArgs {
    /// TE record (te-record/1).
    pub input: PathBuf,
    /// Shaft whose orders are the x axis (and whose synchronous average is taken).
    #[arg(long, value_enum, default_value = "pinion")]
    pub shaft: ShaftArg,
    /// Highest order (of that shaft) plotted and tabulated; default 4 mesh harmonics.
    #[arg(long)]
    pub max_order: Option<f64>,
    /// Remove orders up to and including this one (of that shaft) before analysis.
    #[arg(long)]
    pub high_pass: Option<f64>,
    /// Mesh harmonic to demodulate (McFadden).
    #[arg(long, default_value_t = 1)]
    pub harmonic: u32,
    /// Output folder, replaced as a whole (default: out/spectrum/<record name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot files to write.
    #[arg(long, value_enum, default_value = "svg")]
    pub plots: PlotArg,
}

fn sig(e: crate::signal::SignalError, a: &SpectrumArgs) -> CliError {
    CliError::new(format!("error: {}: {e}", a.input.display()))
}

pub fn run(args: &SpectrumArgs) -> Result<Outcome, CliError> {
    let set = crate::fsio::OutputSet::for_command(args.out.as_deref(), "spectrum", &args.input)?;
    let final_out = set.final_dir().to_path_buf();
    let (mut rec, mut warnings) = TeRecord::read(&args.input)?;
    let shaft = match args.shaft {
        ShaftArg::Pinion => Shaft::Pinion,
        ShaftArg::Gear => Shaft::Gear,
    };
    let name = stem(&args.input);
    let out = set.dir();
    let mut written = Vec::new();
    let mut report = String::new();
    let _ = writeln!(
        report,
        "spectrum: {} ({}:{} teeth, {} Hz, {} N m), orders of the {} shaft",
        args.input.display(),
        rec.pinion_teeth,
        rec.gear_teeth,
        rec.pinion_speed_hz,
        rec.pinion_torque_nm,
        shaft.as_str()
    );
    if let Some(h) = args.high_pass {
        rec = remove_low_orders(&rec, shaft, h).map_err(|e| sig(e, args))?;
        let p = out.join(format!("{name}-highpass.csv"));
        rec.write(&p)?;
        written.push(p);
        let _ = writeln!(
            report,
            "high-pass: {} orders <= {h} removed",
            shaft.as_str()
        );
    }
    let spec = order_spectrum(&rec, shaft).map_err(|e| sig(e, args))?;
    warnings.extend(spec.warnings.iter().cloned());
    let teeth = match shaft {
        Shaft::Pinion => rec.pinion_teeth,
        Shaft::Gear => rec.gear_teeth,
    };
    let max_order = args.max_order.unwrap_or((4 * teeth) as f64);
    let _ = writeln!(
        report,
        "analysed {} pinion revolution(s); resolution {:.4} {} orders",
        spec.pinion_revs,
        spec.orders_per_pinion_order / spec.pinion_revs as f64,
        shaft.as_str()
    );

    let mut csv = format!(
        "# order spectrum of {}: A cos(k theta + phase), theta from the {} index\n{}_order,pinion_order,amplitude_arcsec,phase_rad,level_db\n",
        args.input.display(),
        shaft.as_str(),
        shaft.as_str()
    );
    for l in &spec.lines {
        if l.order > max_order {
            break;
        }
        let _ = writeln!(
            csv,
            "{:.6},{:.6},{:.6},{:.6},{:.3}",
            l.order,
            l.order / spec.orders_per_pinion_order,
            l.amplitude,
            l.phase,
            db(l.amplitude, 1.0)
        );
    }
    write_text(
        out.join(format!("{name}-spectrum-{}.csv", shaft.as_str())),
        &csv,
        &mut written,
    )?;

    let avg = synchronous_average(&rec, shaft).map_err(|e| sig(e, args))?;
    let mut csv = format!(
        "# {}-synchronous average of {} ({:.0} revolutions)\n{}_angle_rad,te_arcsec\n",
        shaft.as_str(),
        args.input.display(),
        avg.averages,
        shaft.as_str()
    );
    for (a, v) in avg.angle_rad.iter().zip(&avg.te_arcsec) {
        let _ = writeln!(csv, "{a:.9},{v:.6}");
    }
    write_text(
        out.join(format!("{name}-sync-{}.csv", shaft.as_str())),
        &csv,
        &mut written,
    )?;
    let basic = basic_period_average(&rec).map_err(|e| sig(e, args))?;
    let p = out.join(format!("{name}-basic-period.csv"));
    basic.write(&p)?;
    written.push(p);

    let bands = spectral_bands(&rec, &BandOptions::default()).map_err(|e| sig(e, args))?;
    let mut csv = String::from("band,pinion_order,amplitude_arcsec,phase_rad,level_db\n");
    let _ = writeln!(
        report,
        "\n{:<28} {:>12} {:>12} {:>10} {:>8}",
        "band", "pinion order", "amplitude", "phase", "level"
    );
    let _ = writeln!(
        report,
        "{:<28} {:>12} {:>12} {:>10} {:>8}",
        "", "", "[arcsec]", "[rad]", "[dB]"
    );
    for b in &bands.bands {
        let _ = writeln!(
            csv,
            "{},{:.6},{:.6},{:.6},{:.3}",
            b.label, b.pinion_order, b.amplitude_arcsec, b.phase_rad, b.db
        );
        let show = matches!(
            b.kind,
            crate::signal::spectra::BandKind::PinionOrder(_)
                | crate::signal::spectra::BandKind::GearOrder(_)
                | crate::signal::spectra::BandKind::Mesh(_)
        ) || matches!(b.kind, crate::signal::spectra::BandKind::Sideband { offset, .. } if offset.abs() == 1);
        if show {
            let _ = writeln!(
                report,
                "{:<28} {:>12.4} {:>12.4} {:>10.4} {:>8.2}",
                b.label, b.pinion_order, b.amplitude_arcsec, b.phase_rad, b.db
            );
        }
    }
    let nf = bands.noise;
    let _ = writeln!(
        csv,
        "noise floor (median line),,{:.6},,{:.3}",
        nf.amplitude_arcsec, nf.db
    );
    write_text(out.join(format!("{name}-bands.csv")), &csv, &mut written)?;
    let _ = writeln!(
        report,
        "noise floor: median line {:.4} arcsec ({:.1} dB re 1 arcsec) over {} {} lines up to pinion order {:.0}; their RMS {:.3} arcsec",
        nf.amplitude_arcsec,
        nf.db,
        nf.lines,
        match nf.method {
            NoiseMethod::NonSynchronous => "non-synchronous",
            NoiseMethod::SynchronousCarpet => "off-mesh shaft-order (one period only)",
        },
        nf.max_pinion_order,
        nf.rms_arcsec
    );

    let demod = mesh_demodulation(&avg, args.harmonic, None);
    let mut fig_panels = vec![
        figures::te_panel(
            "TE record and its basic-period average",
            rec.pinion_teeth,
            &[
                Curve {
                    label: "record",
                    angle_rad: &rec.pinion_angle_rad,
                    te_arcsec: &rec.te_demeaned(),
                },
                Curve {
                    label: "basic-period average",
                    angle_rad: &basic.pinion_angle_rad,
                    te_arcsec: &basic.te_arcsec,
                },
            ],
        ),
        figures::spectrum_panel(
            &format!("order spectrum ({} pinion rev)", spec.pinion_revs),
            &spec,
            teeth,
            max_order,
        ),
        figures::sync_panel(&format!("{}-synchronous average", shaft.as_str()), &avg),
    ];
    match demod {
        Ok(d) => {
            let mut csv = format!(
                "# mesh harmonic {} demodulated (+-{} orders) from the {}-synchronous average\n{}_angle_rad,amplitude_arcsec,phase_rad\n",
                d.harmonic,
                d.half_band,
                shaft.as_str(),
                shaft.as_str()
            );
            for i in 0..d.angle_rad.len() {
                let _ = writeln!(
                    csv,
                    "{:.9},{:.6},{:.6}",
                    d.angle_rad[i], d.amplitude_arcsec[i], d.phase_rad[i]
                );
            }
            write_text(
                out.join(format!("{name}-mesh-demod.csv")),
                &csv,
                &mut written,
            )?;
            let (amin, amax) = d
                .amplitude_arcsec
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let pp = d
                .phase_rad
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let _ = writeln!(
                report,
                "mesh harmonic {} demodulation: amplitude {:.4}..{:.4} arcsec, phase range {:.4} rad",
                d.harmonic,
                amin,
                amax,
                pp.1 - pp.0
            );
            fig_panels.extend(figures::mesh_demod_panels(&d, teeth));
        }
        Err(e) => warnings.push(format!("mesh demodulation skipped: {e}")),
    }
    write_figure(
        &Figure::new(fig_panels),
        out,
        &format!("{name}-spectrum"),
        args.plots,
        &mut written,
    )?;
    for w in &warnings {
        let _ = writeln!(report, "warning: {w}");
    }
    let _ = writeln!(
        report,
        "\nwrote {} file(s) to {}",
        written.len() + 1,
        final_out.display()
    );
    print!("{report}");
    write_text(
        out.join(format!("{name}-spectrum-summary.txt")),
        &report,
        &mut written,
    )?;
    set.commit()?;
    Ok(Outcome::Success)
}
