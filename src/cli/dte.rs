//! `gearfe dte`: modes of the 12-DOF model, a speed sweep of dynamic TE, and the fits of the
//! unknown stiffnesses (see `docs/DTE.md`).

use super::{CliError, Outcome};
use crate::gear::dynamic::{
    effects::DynEffects,
    fit, modal,
    params::DynParams,
    report,
    simulate::{excitation_for_torque, Method, Simulator, SolverSettings},
    sweep::{self, SweepRow},
    transient::{Duration, Integrator},
};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Direct periodic steady state (harmonic balance, default).
    Periodic,
    /// Dormand-Prince 5(4) adaptive Runge-Kutta.
    Dopri5,
    /// Newmark average acceleration (implicit trapezoidal).
    Newmark,
}

#[derive(Args, Debug)]
pub struct DteArgs {
    /// Parameter file (gearfe-dte/1 TOML, e.g. decks/dte/thesis-steel.toml).
    pub input: PathBuf,
    /// Pinion speeds [Hz]: start:stop:step (inclusive) or a comma list. Without it only the
    /// modes are computed.
    #[arg(long)]
    pub speeds: Option<String>,
    /// Pinion torque [N m] (default: the file's operating torque).
    #[arg(long)]
    pub torque: Option<f64>,
    /// Add an effect or calibration term, NAME=key=value,... (repeatable), e.g.
    /// torque_fluctuation=fraction=0.02,phase_rad=0.5 or mesh_stiffness_scale=scale=0.9.
    #[arg(long = "with", value_name = "EFFECT")]
    pub with: Vec<String>,
    /// Output folder, replaced as a whole (default: out/dte/<parameter file name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Steady-state method.
    #[arg(long, value_enum, default_value_t = MethodArg::Periodic)]
    pub method: MethodArg,
    /// Relative tolerance of dopri5.
    #[arg(long, default_value_t = 1e-6)]
    pub rtol: f64,
    /// Newmark steps per output sample.
    #[arg(long, default_value_t = 1)]
    pub substeps: usize,
    /// Simulate a fixed time [s] (thesis: 2) instead of running until steady.
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Transient criterion: stop when successive basic periods differ by less than this
    /// fraction of the TE peak-to-peak.
    #[arg(long, default_value_t = 1e-4)]
    pub steady_tol: f64,
    /// Output / periodic-solver grid in samples per mesh cycle (default: the excitation's).
    #[arg(long)]
    pub samples_per_mesh: Option<usize>,
    /// Write a te-record and plots for every speed (default: records for every speed, plots
    /// for the lowest, highest and peak speeds).
    #[arg(long)]
    pub plot_each: bool,
    /// Fit the appendix I / table 7.2 parameter set: INPUT is the steel deck, this the nylon
    /// deck; the collar start values come from --with extra_inertia=... if given.
    #[arg(long, value_name = "NYLON.toml")]
    pub fit_appendix_i: Option<PathBuf>,
    /// Fit the shaft bending stiffness so that the in-phase lateral mode sits at HZ.
    #[arg(long, value_name = "HZ")]
    pub fit_in_phase: Option<f64>,
}

fn err(e: impl std::fmt::Display) -> CliError {
    CliError::new(format!("error: {e}"))
}

fn fmt_speed(s: f64) -> String {
    format!("{s:.3}")
        .trim_end_matches('0')
        .trim_end_matches('.')
        .to_string()
}

pub fn run(a: &DteArgs) -> Result<Outcome, CliError> {
    // The flags are checked before any work (a bad --speeds used to show after the modes).
    let speeds = a
        .speeds
        .as_deref()
        .map(sweep::parse_speeds)
        .transpose()
        .map_err(err)?;
    let set = crate::fsio::OutputSet::for_command(a.out.as_deref(), "dte", &a.input)?;
    let final_out = set.final_dir().to_path_buf();
    let out = set.dir();
    let params = DynParams::read(&a.input).map_err(err)?;
    let mut fx = DynEffects::default();
    for w in &a.with {
        fx.apply_spec(w).map_err(err)?;
    }

    if let Some(nylon_path) = &a.fit_appendix_i {
        let nylon = DynParams::read(nylon_path).map_err(err)?;
        let b = fx.extra_body();
        let collars = if b[0] > 0.0 || b[2] > 0.0 {
            (b[0], b[2])
        } else {
            (0.4, 0.0016)
        };
        let mut collar_deck = params.clone();
        collar_deck.collars.pinion_mass_kg = collars.0;
        collar_deck.collars.pinion_inertia_kg_m2 = collars.1;
        let x0 = fit::appendix_i_x(&params, &nylon, &collar_deck);
        let r = fit::appendix_i(&params, &nylon, &x0);
        let text = report::fit_text(&r);
        println!("Fit of the consistent parameter set to appendix I and table 7.2\n{text}");
        crate::fsio::write_file(&out.join("fit-appendix-i.txt"), text.as_bytes())?;
        set.commit()?;
        return Ok(Outcome::Success);
    }
    if let Some(hz) = a.fit_in_phase {
        let r = fit::shaft_bending_for_in_phase(&params, hz);
        let text = report::fit_text(&r);
        println!("Shaft bending stiffness for an in-phase lateral mode at {hz} Hz\n{text}");
        crate::fsio::write_file(&out.join("fit-in-phase.txt"), text.as_bytes())?;
        set.commit()?;
        return Ok(Outcome::Success);
    }

    // A rig-file source runs the static TE solver at the sweep torque.
    let excitation =
        excitation_for_torque(&params, a.torque.unwrap_or(params.pinion_torque_nm)).map_err(err)?;
    let method = match a.method {
        MethodArg::Periodic => Method::Periodic,
        MethodArg::Dopri5 => Method::Transient(Integrator::Dopri5 { rtol: a.rtol }),
        MethodArg::Newmark => Method::Transient(Integrator::Newmark {
            substeps: a.substeps,
        }),
    };
    let duration = match a.seconds {
        Some(s) => Duration::Fixed { seconds: s },
        None => Duration::UntilSteady {
            tol: a.steady_tol,
            max_periods: 400,
        },
    };
    let settings = SolverSettings {
        method,
        duration,
        samples_per_mesh: a.samples_per_mesh,
        ..Default::default()
    };
    let sim = Simulator::new(params.clone(), excitation, settings);
    if let Some(speeds) = &speeds {
        sweep::check_sweep(&sim, speeds).map_err(err)?;
    }
    let model = sim.model(&fx);
    let modes = modal::modes(&model).map_err(err)?;
    println!(
        "{}: 12-DOF modes at mean mesh stiffness {:.4e} N/m\n{}",
        params.name,
        model.km_mean,
        modal::appendix_i_table(&modes)
    );
    crate::fsio::write_file(&out.join("modes.csv"), report::modes_csv(&modes).as_bytes())?;
    crate::fsio::write_file(
        &out.join("modes.txt"),
        modal::appendix_i_table(&modes).as_bytes(),
    )?;
    let te_mode = modal::te_mode(&modes).map(|m| m.freq_hz);
    let predicted = te_mode.map(|f| f / params.pinion_teeth as f64);
    if let (Some(f), Some(s)) = (te_mode, predicted) {
        println!(
            "mode the tooth-mesh TE excites (rolling): {f:.2} Hz -> first-harmonic resonance at \
             pinion speed {s:.3} Hz ({} teeth)",
            params.pinion_teeth
        );
    }
    let Some(speeds) = speeds else {
        set.commit()?;
        println!("outputs in {}", final_out.display());
        return Ok(Outcome::Success);
    };
    let torque = a.torque.unwrap_or(params.pinion_torque_nm);
    let pb = indicatif::ProgressBar::new(speeds.len() as u64);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} speeds {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let t0 = std::time::Instant::now();
    let results = sweep::sweep(&sim, &speeds, torque, &fx, &|| pb.inc(1));
    pb.finish_and_clear();
    let elapsed = t0.elapsed().as_secs_f64();
    let mut rows = Vec::new();
    let mut ok = Vec::new();
    for (s, r) in speeds.iter().zip(&results) {
        match r {
            Ok(r) => {
                rows.push(SweepRow::of(r));
                ok.push(r);
            }
            Err(e) => eprintln!("warning: speed {s} Hz failed: {e}"),
        }
    }
    println!(
        "\nsweep: {} speeds in {elapsed:.2} s ({}), torque {torque} N m\n{:>9} {:>10} {:>10} {:>10} {:>9} {:>8} {:>8} {:>9}",
        rows.len(),
        ok.first().map_or("-".to_string(), |r| r.info.method.clone()),
        "speed Hz",
        "mesh1 as",
        "mesh2 as",
        "mesh3 as",
        "x static",
        "K_v",
        "no cont",
        "change"
    );
    for r in &rows {
        println!(
            "{:>9.3} {:>10.4} {:>10.4} {:>10.4} {:>9.3} {:>8.4} {:>8.3} {:>9.1e}",
            r.speed_hz,
            r.mesh_harmonics_arcsec[0],
            r.mesh_harmonics_arcsec[1],
            r.mesh_harmonics_arcsec[2],
            r.mesh_harmonic_ratio,
            r.dynamic_factor,
            r.contact_lost_fraction,
            r.last_change
        );
    }
    let peak = sweep::resonance_speed(&rows);
    if let Some((s, amp)) = peak {
        println!(
            "largest first mesh harmonic {amp:.4} arcsec near {s:.3} Hz{}",
            predicted.map_or(String::new(), |p| format!(" (TE mode predicts {p:.3} Hz)"))
        );
    }
    crate::fsio::write_file(&out.join("sweep.csv"), report::sweep_csv(&rows).as_bytes())?;
    let fig = report::sweep_figure(&rows, predicted, &params.name);
    crate::plot::write_svg(&fig, &out.join("sweep.svg"))?;
    crate::plot::write_png(&fig, &out.join("sweep.png"))?;
    let peak_idx = rows
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.mesh_harmonics_arcsec[0].total_cmp(&y.1.mesh_harmonics_arcsec[0]))
        .map(|(i, _)| i);
    for (i, r) in ok.iter().enumerate() {
        let tag = fmt_speed(r.speed_hz);
        let note = format!("gearfe dte {} ({})", params.name, r.info.method);
        r.to_te_record(&note)
            .write(&out.join(format!("te-{tag}hz.csv")))?;
        crate::fsio::write_file(
            &out.join(format!("dyn-{tag}hz.csv")),
            report::run_csv(r).as_bytes(),
        )?;
        if a.plot_each || i == 0 || i + 1 == ok.len() || Some(i) == peak_idx {
            crate::plot::write_svg(&report::run_figure(r), &out.join(format!("te-{tag}hz.svg")))?;
            crate::plot::write_svg(
                &report::demod_figure(r),
                &out.join(format!("demod-{tag}hz.svg")),
            )?;
        }
    }
    set.commit()?;
    println!("outputs in {}", final_out.display());
    Ok(Outcome::Success)
}
