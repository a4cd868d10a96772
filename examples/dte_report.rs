//! The verification numbers behind docs/DTE.md: appendix I and table 7.2 against the fitted
//! decks (every slot, model value, error), the TE-mode resonance speeds, and the quasi-static
//! limit at 0.5 Hz.
//!
//! `cargo run --release --example dte_report`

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

fn main() {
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
