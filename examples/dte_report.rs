//! The verification numbers behind docs/DTE.md: appendix I and table 7.2 against the fitted
//! decks (every slot, model value, error), the TE-mode resonance speeds, and the quasi-static
//! limit at 0.5 Hz.
//!
//! `cargo run --release --example dte_report [-- --timing]`: with `--timing` only the
//! 41-speed x 2 s sweeps are run once each, printing wall time and process CPU time (Linux
//! /proc/self/stat), so that the 2-core figure can be judged on a loaded machine.

use gearfe::dsp;
use gearfe::gear::dynamic::{
    effects::DynEffects,
    fit, modal,
    modal::ModeClass,
    model::Model,
    params::DynParams,
    periodic::{self, PeriodicProblem, Transfers},
    simulate::{excitation_for, Simulator, SolverSettings},
};
use std::f64::consts::TAU;
use std::path::Path;

/// Process user + system CPU time [s] (Linux; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the ")" of the command name: utime is the 12th, stime the 13th.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

fn timing() {
    use gearfe::gear::dynamic::{
        simulate::Method,
        sweep,
        transient::{Duration, Integrator},
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/dte");
    let p = DynParams::read(&root.join("thesis-steel.toml")).expect("deck");
    let speeds = sweep::parse_speeds("2:12:0.25").expect("speeds");
    for (name, method, spm) in [
        (
            "dopri5 rtol 1e-6, 64/mesh",
            Method::Transient(Integrator::Dopri5 { rtol: 1e-6 }),
            None,
        ),
        (
            "dopri5 rtol 1e-6, 16/mesh",
            Method::Transient(Integrator::Dopri5 { rtol: 1e-6 }),
            Some(16),
        ),
        (
            "newmark, 64/mesh",
            Method::Transient(Integrator::Newmark { substeps: 1 }),
            None,
        ),
        ("periodic, 64/mesh", Method::Periodic, None),
    ] {
        let sim = Simulator::new(
            p.clone(),
            excitation_for(&p).expect("exc"),
            SolverSettings {
                method,
                duration: Duration::Fixed { seconds: 2.0 },
                samples_per_mesh: spm,
                ..Default::default()
            },
        );
        let (c0, t0) = (cpu_seconds(), std::time::Instant::now());
        let r = sweep::sweep(&sim, &speeds, 40.0, &DynEffects::default(), &|| {});
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
        let evals: usize = r
            .iter()
            .map(|x| x.as_ref().map_or(0, |x| x.info.rhs_evals))
            .sum();
        println!(
            "41 speeds x 2 s, {name}: wall {wall:.2} s, CPU {cpu:.2} s (2 idle cores: ~{:.2} s), \
             {evals} rhs evaluations, h1 at 8 Hz {:.4} arcsec",
            cpu / 2.0,
            r[24]
                .as_ref()
                .map_or(f64::NAN, |x| x.mesh_harmonic(1).amplitude)
        );
    }
}

fn main() {
    if std::env::args().any(|a| a == "--timing") {
        timing();
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/dte");
    let names = [
        "thesis-steel.toml",
        "thesis-steel-collars.toml",
        "thesis-nylon.toml",
        "thesis-nylon-collars.toml",
    ];
    let mut within = 0;
    let mut total = 0;
    for (c, name) in names.iter().enumerate() {
        let p = DynParams::read(&root.join(name)).expect("deck");
        let ms = modal::modes(&Model::new(&p, &DynEffects::default())).expect("modes");
        println!("\n== {} ({name})", fit::APPENDIX_I[c].0);
        println!("{}", modal::appendix_i_table(&ms));
        println!(
            "{:>4} {:>10} {:>22} {:>10} {:>8}",
            "slot", "app. I Hz", "class", "model Hz", "err %"
        );
        for (slot, a) in fit::appendix_i_assignment(c).iter().enumerate() {
            let want = fit::APPENDIX_I[c].1[slot];
            let got = a.map(|(class, rank)| match class {
                ModeClass::RigidBody => 0.0,
                ModeClass::Rolling => modal::te_mode(&ms).map_or(f64::NAN, |m| m.freq_hz),
                _ => modal::class_freqs(&ms, class)
                    .get(rank)
                    .copied()
                    .unwrap_or(f64::NAN),
            });
            let (cls, g, e) = match (a, got) {
                (Some((cl, r)), Some(g)) => (
                    format!("{} {}", cl.as_str(), r),
                    format!("{g:.2}"),
                    if want > 0.0 {
                        let e = 100.0 * (g - want) / want;
                        total += 1;
                        if e.abs() < 5.0 {
                            within += 1;
                        }
                        format!("{e:+.2}")
                    } else {
                        "-".into()
                    },
                ),
                _ => {
                    total += 1;
                    ("(no counterpart)".into(), "-".into(), "-".into())
                }
            };
            println!("{slot:>4} {want:>10.2} {cls:>22} {g:>10} {e:>8}");
        }
        let te = modal::te_mode(&ms).expect("te mode").freq_hz;
        let t72 = fit::TABLE_7_2[c];
        println!(
            "table 7.2: {t72} Hz, model TE (rolling) mode {te:.2} Hz ({:+.2} %), resonance at \
             pinion speed {:.3} Hz",
            100.0 * (te - t72) / t72,
            te / p.pinion_teeth as f64
        );
    }
    println!("\nappendix I non-zero frequencies within 5 %: {within} of {total}");

    // Quasi-static limit at 0.5 Hz (issue 6): mesh approach delta and encoder TE y against
    // the static TE y_s, sinusoidal and rectangular (deck) excitations.
    let p = DynParams::read(&root.join("thesis-steel.toml")).expect("deck");
    let w0 = p.mesh_load_n(40.0);
    let n_mesh = 64;
    let n = 32 * n_mesh;
    let sine: Vec<f64> = (0..n)
        .map(|i| w0 / 3e8 + 1e-6 * (32.0 * TAU * i as f64 / n as f64).cos())
        .collect();
    let sine_exc =
        gearfe::gear::dynamic::excitation::MeshExcitation::from_table(32, 32, 3e8, sine, w0);
    for (label, exc) in [
        ("sinusoidal 1 um", sine_exc),
        (
            "deck rectangular",
            excitation_for(&p).expect("exc").at_load(w0),
        ),
    ] {
        let sim = Simulator::new(p.clone(), exc.clone(), SolverSettings::default());
        let model = sim.model(&DynEffects::default());
        for speed in [0.05, 0.5, 2.0] {
            let period = 1.0 / speed;
            let tr = Transfers::new(&model, exc.len(), period);
            let t1 = vec![w0 * model.r1; exc.len()];
            let t2 = vec![w0 * model.r2; exc.len()];
            let sol = periodic::solve(&PeriodicProblem {
                model: &model,
                transfers: &tr,
                k: &exc.k_m_n_per_m,
                y_s: &exc.y_s_m,
                load_n: w0,
                motor_torque: &t1,
                load_torque: &t2,
                contact_loss: false,
                tol: 1e-12,
            })
            .expect("periodic");
            let rel = |x: &[f64]| {
                let d: Vec<f64> = x.iter().zip(&exc.y_s_m).map(|(a, b)| a - b).collect();
                dsp::rms_about_mean(&d) / dsp::rms_about_mean(&exc.y_s_m)
            };
            let h = |x: &[f64]| dsp::order_component(x, 1.0, 32.0).amplitude;
            println!(
                "{label}, {speed} Hz: rms(delta - y_s)/rms(y_s) = {:.4} %, rms(y - y_s)/rms(y_s) = \
                 {:.3} %, mesh h1 delta/y_s = {:.5}, y/y_s = {:.5}",
                100.0 * rel(&sol.delta_m),
                100.0 * rel(&sol.te_m),
                h(&sol.delta_m) / h(&exc.y_s_m),
                h(&sol.te_m) / h(&exc.y_s_m)
            );
        }
    }
}
