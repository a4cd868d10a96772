//! Verification of the 12-DOF dynamic TE model (issue 6). Each test names the source of its
//! expected value; parameter sets are the project's own decks under `decks/dte/`.

use gearfe::dsp;
use gearfe::formats::te_record::TeRecord;
use gearfe::gear::dynamic::{
    effects::DynEffects,
    excitation::MeshExcitation,
    fit, modal,
    modal::ModeClass,
    model::{Model, Vec12, NDOF, TH1, TH2},
    params::DynParams,
    simulate::{excitation_for, Conditions, Method, RunResult, Simulator, SolverSettings},
    sweep::{self, SweepRow},
    transient::{self, Drive, Duration, Integrator},
};
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

fn deck_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("decks/dte")
        .join(name)
}

fn deck(name: &str) -> DynParams {
    DynParams::read(&deck_path(name)).unwrap()
}

fn modes_of(p: &DynParams) -> Vec<modal::Mode> {
    modal::modes(&Model::new(p, &DynEffects::default())).unwrap()
}

/// Thesis steel deck with negligible couplings (only the gear pair itself matters).
fn free_pair() -> DynParams {
    let mut p = deck("thesis-steel.toml");
    p.input_coupling_n_m_per_rad = 1e-6;
    p.output_coupling_n_m_per_rad = 1e-6;
    p.motor_coupling_n_m_per_rad = 1e-6;
    p.load_coupling_n_m_per_rad = 1e-6;
    p.damping.coupling_ratio = 0.0;
    p
}

fn run(sim: &Simulator, speed: f64, torque: f64, fx: &DynEffects) -> RunResult {
    sim.run(&Conditions {
        speed_hz: speed,
        pinion_torque_nm: torque,
        effects: fx.clone(),
    })
    .unwrap()
}

fn sinusoidal_excitation(spm: usize, amp_m: f64, load_n: f64, km: f64) -> MeshExcitation {
    let n = 32 * spm;
    let ys = (0..n)
        .map(|i| load_n / km + amp_m * (32.0 * TAU * i as f64 / n as f64).cos())
        .collect();
    MeshExcitation::from_table(32, 32, km, ys, load_n)
}

#[test]
fn closed_form_torsional_mesh_mode_with_rigid_supports() {
    // Two gears on a mesh spring, no lateral freedom: omega^2 = k (r1^2/J1 + r2^2/J2).
    let p = free_pair();
    let m = Model::new(&p, &DynEffects::default()).with_rigid_supports();
    let ms = modal::modes(&m).unwrap();
    assert_eq!(ms.len(), 6);
    let (k, r, j): (f64, f64, f64) = (3.0e8, 0.0463, 0.0025);
    let want = (k * (r * r / j + r * r / j)).sqrt() / TAU;
    let got = ms.iter().map(|m| m.freq_hz).fold(0.0, f64::max);
    eprintln!(
        "torsional mesh mode 32:32: {got:.9} Hz vs {want:.9} Hz (rel {:.1e})",
        (got - want) / want
    );
    assert!(((got - want) / want).abs() < 1e-9, "{got} vs {want}");
    // Unequal wheels: 32:49-like radii and inertias.
    let mut p2 = free_pair();
    p2.gear_base_radius_m = 0.0709;
    p2.gear_inertia_kg_m2 = 0.0131;
    let m2 = Model::new(&p2, &DynEffects::default()).with_rigid_supports();
    let got2 = modal::modes(&m2)
        .unwrap()
        .iter()
        .map(|m| m.freq_hz)
        .fold(0.0, f64::max);
    let want2 = (k * (r * r / j + 0.0709f64.powi(2) / 0.0131)).sqrt() / TAU;
    eprintln!(
        "torsional mesh mode unequal wheels: {got2:.9} Hz vs {want2:.9} Hz (rel {:.1e})",
        (got2 - want2) / want2
    );
    assert!(((got2 - want2) / want2).abs() < 1e-9, "{got2} vs {want2}");
}

#[test]
fn single_dof_forced_response_matches_closed_form_amplitude_and_phase() {
    // m_e y'' + c y' + k y = k y_s with y_s = Y cos(w t): y = Y k / (k - m_e w^2 + i c w),
    // c = 2 zeta sqrt(k m_e), m_e = J1 J2 / (J1 r2^2 + J2 r1^2) (Ozguven & Houser).
    let p = free_pair();
    let (k, r, j, zeta): (f64, f64, f64, f64) = (3.0e8, 0.0463, 0.0025, 0.10);
    let me = j * j / (2.0 * j * r * r);
    let c = 2.0 * zeta * (k * me).sqrt();
    let amp = 1e-6;
    // No mean load: with negligible couplings a mean torque would twist them by T/k ~ 1e7 rad.
    let w0 = 0.0;
    let exc = sinusoidal_excitation(64, amp, w0, k);
    for speed in [20.0, 100.0, 112.0, 130.0] {
        let mut sim = Simulator::new(p.clone(), exc.clone(), SolverSettings::default());
        sim.settings.method = Method::Periodic;
        // Rigid supports: run the model through the periodic solver directly.
        let model = sim.model(&DynEffects::default()).with_rigid_supports();
        let w = TAU * 32.0 * speed;
        let h = nalgebra::Complex::new(k, 0.0) / nalgebra::Complex::new(k - me * w * w, c * w);
        let n = exc.len();
        let period = 1.0 / speed;
        let tr = gearfe::gear::dynamic::periodic::Transfers::new(&model, n, period);
        let t1 = vec![w0 * r; n];
        let sol = gearfe::gear::dynamic::periodic::solve(
            &gearfe::gear::dynamic::periodic::PeriodicProblem {
                model: &model,
                transfers: &tr,
                k: &exc.k_m_n_per_m,
                y_s: &exc.y_s_m,
                load_n: w0,
                motor_torque: &t1,
                load_torque: &t1,
                contact_loss: false,
                tol: 1e-12,
            },
        )
        .unwrap();
        let line = dsp::order_component(&sol.te_m, 1.0, 32.0);
        let want_amp = amp * h.norm();
        eprintln!(
            "SDOF {speed} Hz: periodic amplitude rel {:.1e}, phase {:.1e} rad",
            (line.amplitude - want_amp) / want_amp,
            line.phase - h.arg()
        );
        assert!(
            ((line.amplitude - want_amp) / want_amp).abs() < 1e-6,
            "{speed} Hz: {} vs {want_amp}",
            line.amplitude
        );
        assert!(
            (line.phase - h.arg()).abs() < 1e-6,
            "{speed} Hz: {} vs {}",
            line.phase,
            h.arg()
        );
        // The same through Newmark time integration (trapezoidal: frequency error (wh)^2/12).
        let drive = Drive {
            model: &model,
            exc: &exc,
            omega_s: TAU * speed,
            load_n: w0,
            torque_fluctuation: None,
            noise: None,
            contact_loss: false,
        };
        let t = transient::integrate(
            &drive,
            Integrator::Newmark { substeps: 8 },
            Duration::UntilSteady {
                tol: 1e-7,
                max_periods: 400,
            },
            n,
            period,
            1,
            None,
        )
        .unwrap();
        let lt = dsp::order_component(&t.te_m, 1.0, 32.0);
        eprintln!(
            "SDOF {speed} Hz: Newmark amplitude rel {:.1e}, phase {:.1e} rad",
            (lt.amplitude - want_amp) / want_amp,
            lt.phase - h.arg()
        );
        assert!(
            ((lt.amplitude - want_amp) / want_amp).abs() < 2e-3,
            "{speed} Hz newmark {}",
            lt.amplitude
        );
        assert!(
            (lt.phase - h.arg()).abs() < 2e-3,
            "{speed} Hz newmark phase"
        );
    }
}

/// Appendix I slots a consistent model cannot hold (docs/DTE.md 4.3): case, slot.
const UNMATCHED: [(usize, usize); 9] = [
    (0, 6),  // steel in-phase lateral 348.49 (app. E's mixed k_sh)
    (0, 11), // steel mesh 3102 (app. E's k_m 8.7e7 / 1.5e8, not 3e8)
    (1, 5),  // steel + collars in-phase 199.62
    (1, 11), // steel + collars mesh 2283
    (2, 4),  // nylon 496.84 (no counterpart)
    (2, 10), // nylon 4080
    (2, 11), // nylon 13930
    (3, 5),  // nylon + collars in-phase 263.45
    (3, 7),  // nylon + collars 390.31
];

#[test]
fn fitted_sets_reproduce_appendix_i_and_table_7_2() {
    // Du (1997) appendix I tables I.1-I.4 and table 7.2.
    let cases = [
        deck("thesis-steel.toml"),
        deck("thesis-steel-collars.toml"),
        deck("thesis-nylon.toml"),
        deck("thesis-nylon-collars.toml"),
    ];
    let mut matched = 0;
    for (c, p) in cases.iter().enumerate() {
        let ms = modes_of(p);
        let table = modal::appendix_i_table(&ms);
        let freqs = fit::APPENDIX_I[c].1;
        for (slot, a) in fit::appendix_i_assignment(c).iter().enumerate() {
            let listed_unmatched = UNMATCHED.contains(&(c, slot));
            let Some((class, rank)) = *a else {
                assert!(
                    listed_unmatched,
                    "case {c} slot {slot} unassigned but not listed"
                );
                continue;
            };
            if class == ModeClass::RigidBody {
                assert!(ms[0].freq_hz.abs() < 1e-6);
                continue;
            }
            let got = if class == ModeClass::Rolling {
                modal::te_mode(&ms).unwrap().freq_hz
            } else {
                modal::class_freqs(&ms, class)[rank]
            };
            let err = (got - freqs[slot]) / freqs[slot];
            if listed_unmatched {
                assert!(
                    err.abs() > 0.05,
                    "case {c} slot {slot} now matches: update docs"
                );
            } else {
                assert!(
                    err.abs() < 0.05,
                    "case {c} {class:?}: {got:.2} vs {} ({:+.1}%)\n{table}",
                    freqs[slot],
                    100.0 * err
                );
                matched += 1;
            }
        }
        let te = modal::te_mode(&ms).unwrap().freq_hz;
        let want = fit::TABLE_7_2[c];
        assert!(
            ((te - want) / want).abs() < 0.03,
            "table 7.2 case {c}: {te} vs {want}"
        );
    }
    // 35 of the 44 non-zero appendix I frequencies are held within 5 %.
    assert_eq!(matched, 35);
}

#[test]
fn decks_hold_the_fitted_optimum() {
    // Re-running the documented fit from the deck values must not move them (the decks are
    // the fit's result, rounded to 4 digits).
    let s = deck("thesis-steel.toml");
    let n = deck("thesis-nylon.toml");
    let sc = deck("thesis-steel-collars.toml");
    let nc = deck("thesis-nylon-collars.toml");
    assert_eq!(sc.collars, nc.collars);
    let x0 = fit::appendix_i_x(&s, &n, &sc);
    let r = fit::appendix_i(&s, &n, &x0);
    for (name, (a, b)) in r.names.iter().zip(r.values.iter().zip(x0.iter())) {
        assert!(((a - b) / b).abs() < 2e-3, "{name}: deck {b} vs fit {a}");
    }
}

#[test]
fn app_e_simnon_coefficients_reproduce_appendix_i_steel() {
    // The thesis' own SIMNON coefficient set (app. E), with the printed shaft term
    // ksh (x5 - x1 - x2) and a6 = K56/JH taken with JH = 0.0113 (app. E prints 13640, i.e.
    // JH = 0.113), reproduces appendix I table I.1 within 2.1 %: appendix I comes from that
    // inconsistent set (docs/DTE.md 4.2).
    let (a, c, a1, a3, a4) = (2.0e8, 2.5e7, 7.14e7, 6.49e7, 6.45e6);
    let (b, cc, e) = (1.314e8, 0.38e6, 0.296e6);
    let (ta1, ta2, ta3, ta4, ta5, ta6) = (7567.6, 2567.0, 37840.0, 2500.0, 1233.0, 1506.0 / 0.0113);
    let mut m = faer::Mat::<f64>::zeros(12, 12);
    for (i, g) in [(0, 4), (1, 4), (2, 5), (3, 5)] {
        m[(i, i)] = a;
        m[(i, g)] = -c;
    }
    for (row, sign, b1, b2) in [(4usize, 1.0, 0usize, 1usize), (5, -1.0, 2, 3)] {
        m[(row, row)] = a1;
        m[(row, 9 - row)] = -a3;
        m[(row, b1)] = -a4;
        m[(row, b2)] = -a4;
        m[(row, 6)] = sign * a3;
        m[(row, 7)] = -sign * a3;
    }
    m[(6, 6)] = b + cc;
    m[(6, 7)] = -b;
    m[(6, 4)] = b;
    m[(6, 5)] = -b;
    m[(6, 8)] = -cc;
    m[(7, 6)] = -b;
    m[(7, 7)] = b + e;
    m[(7, 4)] = -b;
    m[(7, 5)] = b;
    m[(7, 10)] = -e;
    m[(8, 8)] = ta1 + ta2;
    m[(8, 9)] = -ta1;
    m[(8, 6)] = -ta2;
    m[(9, 9)] = ta3;
    m[(9, 8)] = -ta3;
    m[(10, 10)] = ta4 + ta5;
    m[(10, 11)] = -ta4;
    m[(10, 7)] = -ta5;
    m[(11, 11)] = ta6;
    m[(11, 10)] = -ta6;
    let ev = m.eigenvalues().unwrap();
    let mut f: Vec<f64> = ev.iter().map(|l| l.re.max(0.0).sqrt() / TAU).collect();
    f.sort_by(f64::total_cmp);
    let want = fit::APPENDIX_I[0].1;
    for (g, w) in f.iter().zip(want.iter()).skip(1) {
        assert!(((g - w) / w).abs() < 0.021, "{g:.2} vs {w}");
    }
    assert!(f[0] < 1e-3);
    // With the consistent two-sided term and table 7.1's ksh the same mode set differs.
    assert!(ev.iter().all(|l| l.im.abs() < 1e-6 * l.re.abs().max(1.0)));
}

fn sweep_rows(p: &DynParams, speeds: &[f64]) -> Vec<SweepRow> {
    let sim = Simulator::new(
        p.clone(),
        excitation_for(p).unwrap(),
        SolverSettings::default(),
    );
    sweep::sweep(&sim, speeds, 40.0, &DynEffects::default(), &|| {})
        .iter()
        .map(|r| SweepRow::of(r.as_ref().unwrap()))
        .collect()
}

#[test]
fn collar_sweeps_resonate_where_the_te_mode_predicts_and_plain_sets_do_not() {
    // Thesis fig. 7.12 / table 7.2: with collars the tooth-mesh TE resonates near 7.3 Hz
    // (steel) and 8.3 Hz (nylon); without collars the resonance (9 / 17 Hz) is outside 2-8 Hz.
    let step = 0.25;
    let speeds: Vec<f64> = (0..=32).map(|i| 4.0 + step * i as f64).collect();
    for name in ["thesis-steel-collars.toml", "thesis-nylon-collars.toml"] {
        let p = deck(name);
        let predicted = modal::te_mode(&modes_of(&p)).unwrap().freq_hz / 32.0;
        let rows = sweep_rows(&p, &speeds);
        let peak = rows
            .iter()
            .max_by(|a, b| a.mesh_harmonics_arcsec[0].total_cmp(&b.mesh_harmonics_arcsec[0]))
            .unwrap();
        eprintln!(
            "{name}: peak {} Hz ({:.3} arcsec, x{:.2} static), TE mode predicts {predicted:.3} Hz",
            peak.speed_hz, peak.mesh_harmonics_arcsec[0], peak.mesh_harmonic_ratio
        );
        assert!(
            (peak.speed_hz - predicted).abs() <= step,
            "{name}: peak {} vs {predicted}",
            peak.speed_hz
        );
        assert!(
            peak.mesh_harmonic_ratio > 2.0,
            "{name}: no resonance ({})",
            peak.mesh_harmonic_ratio
        );
    }
    let speeds: Vec<f64> = (0..=24).map(|i| 2.0 + step * i as f64).collect();
    for name in ["thesis-steel.toml", "thesis-nylon.toml"] {
        let p = deck(name);
        let predicted = modal::te_mode(&modes_of(&p)).unwrap().freq_hz / 32.0;
        assert!(predicted > 8.0 + step, "{name}: {predicted}");
        let rows = sweep_rows(&p, &speeds);
        let h: Vec<f64> = rows.iter().map(|r| r.mesh_harmonics_arcsec[0]).collect();
        eprintln!(
            "{name}: TE mode predicts {predicted:.3} Hz; h1 {:.4} at 2 Hz .. {:.4} arcsec at 8 Hz",
            h[0],
            h[h.len() - 1]
        );
        // No interior peak: the first mesh harmonic rises monotonically towards the resonance
        // above 8 Hz (thesis fig. 7.11: steel rises with speed).
        assert!(h.windows(2).all(|w| w[1] > w[0]), "{name}: {h:?}");
    }
}

#[test]
fn quasi_static_limit_dynamic_te_tends_to_static_te() {
    // As the speed falls the dynamic TE tends to the static TE. Below the first flywheel mode
    // (6.2 Hz) the whole drive train follows: at 0.05 Hz pinion speed (mesh 1.6 Hz) within 2 %.
    // At 0.5 Hz the mesh frequency (16 Hz) is above that mode, the flywheels stand still and
    // the gears turn against the couplings, so the encoders see 5.6 % less than the static TE;
    // the run must then equal the model's own receptance at 16 Hz (docs/DTE.md 6.3).
    let p = deck("thesis-steel.toml");
    let exc = sinusoidal_excitation(64, 1e-6, 40.0 / 0.0463, 3e8);
    let sim = Simulator::new(p.clone(), exc, SolverSettings::default());
    let rel = |r: &RunResult| {
        let d = r
            .te_m
            .iter()
            .zip(&r.static_te_m)
            .map(|(a, b)| a - b)
            .collect::<Vec<_>>();
        dsp::rms_about_mean(&d) / dsp::rms_about_mean(&r.static_te_m)
    };
    let r = run(&sim, 0.05, 40.0, &DynEffects::default());
    eprintln!(
        "encoder TE at 0.05 Hz: rms(y - y_s)/rms(y_s) = {:.2e}",
        rel(&r)
    );
    assert!(rel(&r) < 0.02, "0.05 Hz: {}", rel(&r));
    let r = run(&sim, 0.5, 40.0, &DynEffects::default());
    let ratio = r.mesh_harmonic(1).amplitude / r.static_mesh_harmonic(1).amplitude;
    let model = sim.model(&DynEffects::default());
    let h = modal::Receptance::new(&model).te_per_static_te(TAU * 16.0);
    eprintln!(
        "encoder TE at 0.5 Hz: mesh harmonic / static {ratio:.5}, receptance {:.5}",
        h.norm()
    );
    assert!((ratio - h.norm()).abs() < 1e-6, "{ratio} vs {}", h.norm());
    assert!((ratio - 0.944).abs() < 0.005, "{ratio}");
}

#[test]
fn periodic_solver_agrees_with_both_time_integrators() {
    // Independent methods on the same problem: a smooth (sinusoidal) static TE and the
    // rectangular single/double stiffness wave of the thesis steel set at 4 Hz.
    let p = deck("thesis-steel.toml");
    let w0 = 40.0 / 0.0463;
    for (exc, tol) in [
        (sinusoidal_excitation(128, 1e-6, w0, 3e8), 5e-4),
        (excitation_for(&p).unwrap(), 5e-3),
    ] {
        let mut h = Vec::new();
        for method in [
            Method::Periodic,
            Method::Transient(Integrator::Newmark { substeps: 4 }),
            Method::Transient(Integrator::Dopri5 { rtol: 1e-7 }),
        ] {
            let sim = Simulator::new(
                p.clone(),
                exc.clone(),
                SolverSettings {
                    method,
                    duration: Duration::Fixed { seconds: 6.0 },
                    ..Default::default()
                },
            );
            let r = run(&sim, 4.0, 40.0, &DynEffects::default());
            h.push(r.mesh_harmonic(1));
        }
        for l in &h[1..] {
            assert!(
                ((l.amplitude - h[0].amplitude) / h[0].amplitude).abs() < tol,
                "{h:?}"
            );
            assert!((l.phase - h[0].phase).abs() < 5.0 * tol, "{h:?}");
        }
    }
}

#[test]
fn halving_the_tolerance_changes_the_mesh_harmonic_below_0_1_percent() {
    // Issue 6: Dormand-Prince error control, rtol 1e-6 vs 5e-7, 2 s simulated at 8 Hz (the
    // thesis run length); the change of the first tooth-mesh harmonic must be < 0.1 %.
    let p = deck("thesis-steel.toml");
    let exc = excitation_for(&p).unwrap();
    // Also at a loose tolerance, where the error control sets every step (not the output
    // grid): rtol 1e-4 vs 5e-5. The rhs counts show the tolerance acted.
    for (a, b) in [(1e-6, 5e-7), (1e-4, 5e-5)] {
        let r: Vec<RunResult> = [a, b]
            .iter()
            .map(|&rtol| {
                let sim = Simulator::new(
                    p.clone(),
                    exc.clone(),
                    SolverSettings {
                        method: Method::Transient(Integrator::Dopri5 { rtol }),
                        duration: Duration::Fixed { seconds: 2.0 },
                        ..Default::default()
                    },
                );
                run(&sim, 8.0, 40.0, &DynEffects::default())
            })
            .collect();
        let h: Vec<f64> = r.iter().map(|r| r.mesh_harmonic(1).amplitude).collect();
        eprintln!(
            "rtol {a:e} -> {b:e}: mesh harmonic {:.6} -> {:.6} arcsec ({:.2e}); rhs evals {} -> {}",
            h[0],
            h[1],
            (h[1] - h[0]) / h[0],
            r[0].info.rhs_evals,
            r[1].info.rhs_evals
        );
        assert!(r[1].info.rhs_evals > r[0].info.rhs_evals);
        assert!(((h[1] - h[0]) / h[0]).abs() < 1e-3, "{h:?}");
    }
}

#[test]
fn energy_of_an_undamped_free_run_is_conserved() {
    // No damping, constant mesh stiffness, no load: E = T + V is constant. Drift per second
    // below 1e-6 (Dormand-Prince at rtol 2e-11) and 1e-10 (Newmark average acceleration
    // conserves the energy of linear undamped systems exactly; 1e-10 is accumulated rounding).
    let mut p = deck("thesis-steel.toml");
    p.damping.mesh_ratio = 0.0;
    p.damping.support_ratio = 0.0;
    p.damping.coupling_ratio = 0.0;
    let model = Model::new(&p, &DynEffects::default());
    let exc = MeshExcitation::from_table(32, 32, 3e8, vec![0.0; 2048], 0.0);
    let drive = Drive {
        model: &model,
        exc: &exc,
        omega_s: TAU * 4.0,
        load_n: 0.0,
        torque_fluctuation: None,
        noise: None,
        contact_loss: false,
    };
    // Start in a mix of modes: lateral and torsional displacements and a velocity.
    let mut q = Vec12::zeros();
    q[0] = 1e-6;
    q[4] = 2e-6;
    q[5] = -1e-6;
    q[TH1] = 1e-4;
    q[TH2] = -5e-5;
    let mut v = Vec12::zeros();
    v[9] = 0.01;
    let e0 = transient::energy(&model, &q, &v, 3e8);
    for (integ, dt, steps, tol) in [
        (Integrator::Dopri5 { rtol: 2e-11 }, 1e-3, 1000, 1e-6),
        (Integrator::Newmark { substeps: 10 }, 1e-4, 10000, 1e-10),
    ] {
        let mut worst: f64 = 0.0;
        transient::trace(&drive, integ, (q, v), dt, steps, &mut |_, q, v| {
            let e = transient::energy(&model, q, v, 3e8);
            worst = worst.max(((e - e0) / e0).abs());
        })
        .unwrap();
        let seconds = dt * steps as f64;
        eprintln!("{integ:?}: energy drift {:.2e} per s", worst / seconds);
        assert!(
            worst / seconds < tol,
            "{integ:?}: drift {worst:.3e} over {seconds} s"
        );
    }
    let _ = NDOF;
}

#[test]
fn contact_loss_keeps_the_mesh_force_non_negative_and_solvers_agree() {
    // Near the steel + collars resonance (7.25 Hz) at a light 5 N m with a 10 um mesh-frequency
    // profile error, the linear model pulls (negative mesh force); with contact loss the force
    // is clipped at zero and the periodic Newton solution matches a Newmark run (single-sided
    // impacts, Kahraman & Singh 1990).
    let p = deck("thesis-steel-collars.toml");
    let exc = MeshExcitation::rectangular(32, 32, 1.668, 0.6, 3e8, 40.0 / 0.0463, 1e-5, 64);
    let lin = Simulator::new(p.clone(), exc.clone(), SolverSettings::default());
    let r = run(&lin, 7.25, 5.0, &DynEffects::default());
    assert!(r.force_n.iter().cloned().fold(f64::MAX, f64::min) < 0.0);
    let fx = DynEffects {
        contact_loss: true,
        ..Default::default()
    };
    let rp = run(&lin, 7.25, 5.0, &fx);
    assert_eq!(rp.info.method, "periodic", "{:?}", rp.info);
    assert!(rp.force_n.iter().all(|f| *f >= 0.0));
    assert!(rp.info.contact_lost_fraction > 0.01, "{:?}", rp.info);
    let nm = Simulator::new(
        p,
        exc,
        SolverSettings {
            method: Method::Transient(Integrator::Newmark { substeps: 4 }),
            ..Default::default()
        },
    );
    let rn = run(&nm, 7.25, 5.0, &fx);
    let (a, b) = (rp.mesh_harmonic(1).amplitude, rn.mesh_harmonic(1).amplitude);
    assert!(((a - b) / a).abs() < 0.02, "periodic {a} vs newmark {b}");
    assert!((rp.info.contact_lost_fraction - rn.info.contact_lost_fraction).abs() < 0.02);
}

#[test]
fn torque_fluctuation_appears_at_shaft_order_one_and_matches_time_integration() {
    // 2 % load-torque fluctuation at shaft frequency (te-cases v2): a TE line at pinion order 1
    // that is absent without it; periodic and Newmark agree on it.
    let p = deck("thesis-steel.toml");
    let exc = excitation_for(&p).unwrap();
    let mut fx = DynEffects::default();
    fx.apply_spec("torque_fluctuation=fraction=0.02,phase_rad=0.5")
        .unwrap();
    let per = Simulator::new(p.clone(), exc.clone(), SolverSettings::default());
    let base = run(&per, 4.0, 40.0, &DynEffects::default());
    let with = run(&per, 4.0, 40.0, &fx);
    let o1 = |r: &RunResult| dsp::order_component(&r.te_arcsec(), r.revs as f64, 1.0).amplitude;
    assert!(
        o1(&base) < 1e-9 && o1(&with) > 0.1,
        "{} {}",
        o1(&base),
        o1(&with)
    );
    let nm = Simulator::new(
        p,
        exc,
        SolverSettings {
            method: Method::Transient(Integrator::Newmark { substeps: 2 }),
            duration: Duration::UntilSteady {
                tol: 1e-5,
                max_periods: 400,
            },
            ..Default::default()
        },
    );
    let t = run(&nm, 4.0, 40.0, &fx);
    assert!(
        ((o1(&t) - o1(&with)) / o1(&with)).abs() < 5e-3,
        "{} vs {}",
        o1(&t),
        o1(&with)
    );
}

#[test]
fn extra_inertia_effect_equals_the_collar_deck() {
    // --with extra_inertia gives the same model as the [collars] section.
    let p = deck("thesis-steel.toml");
    let pc = deck("thesis-steel-collars.toml");
    let mut fx = DynEffects::default();
    fx.apply_spec(&format!(
        "extra_inertia=mass_kg={},inertia_kg_m2={}",
        pc.collars.pinion_mass_kg, pc.collars.pinion_inertia_kg_m2
    ))
    .unwrap();
    let a = modal::modes(&Model::new(&p, &fx)).unwrap();
    let b = modes_of(&pc);
    for (x, y) in a.iter().zip(&b) {
        assert!((x.freq_hz - y.freq_hz).abs() <= 1e-9 * y.freq_hz.max(1.0));
    }
}

#[test]
fn dynamic_te_record_round_trips_and_covers_whole_basic_periods() {
    let p = deck("thesis-steel.toml");
    let sim = Simulator::new(
        p.clone(),
        excitation_for(&p).unwrap(),
        SolverSettings::default(),
    );
    let r = run(&sim, 6.0, 40.0, &DynEffects::default());
    let text = r.to_te_record("test").to_text();
    let (rec, warnings) = TeRecord::parse(Path::new("dte.csv"), &text).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(rec.whole_basic_periods(), 1);
    assert_eq!(rec.pinion_speed_hz, 6.0);
    // TE is negative under load (gear lags), about -(W/k + lateral) / r in arcsec.
    let mean = rec.te_arcsec.iter().sum::<f64>() / rec.te_arcsec.len() as f64;
    assert!(mean < -10.0, "{mean}");
    let h = dsp::order_component(&rec.te_arcsec, 1.0, 32.0).amplitude;
    assert!((h - r.mesh_harmonic(1).amplitude).abs() < 1e-4);
    let _ = (TH1, TH2);
}

/// Periodic steady state of `model` under `exc` at `speed` [Hz], balanced mean torques.
fn periodic_at(
    model: &Model,
    exc: &MeshExcitation,
    speed: f64,
) -> gearfe::gear::dynamic::periodic::PeriodicSolution {
    use gearfe::gear::dynamic::periodic;
    let w0 = exc.load_n;
    let n = exc.len();
    let tr = periodic::Transfers::new(model, n, exc.revs as f64 / speed);
    let t1 = vec![w0 * model.r1; n];
    let t2 = vec![w0 * model.r2; n];
    periodic::solve(&periodic::PeriodicProblem {
        model,
        transfers: &tr,
        k: &exc.k_m_n_per_m,
        y_s: &exc.y_s_m,
        load_n: w0,
        motor_torque: &t1,
        load_torque: &t2,
        contact_loss: false,
        tol: 1e-12,
    })
    .unwrap()
}

/// rms(x - y_s) / rms(y_s - mean y_s).
fn rel_to_static(x: &[f64], ys: &[f64]) -> f64 {
    let d: Vec<f64> = x.iter().zip(ys).map(|(a, b)| a - b).collect();
    dsp::rms_about_mean(&d) / dsp::rms_about_mean(ys)
}

#[test]
fn quasi_static_limit_at_half_hertz_for_the_mesh_deflection() {
    // Issue 6: at 0.5 Hz pinion speed the dynamic TE is within 2 % of the static TE. The static
    // TE (gear::ste) is the flanks' approach along the line of action; its dynamic counterpart
    // is the mesh deflection delta = x5 - x6 + r1 th1 - r2 th2, which at 0.5 Hz (mesh 16 Hz,
    // far below the 287 Hz rolling mode) follows y_s: the mesh force varies only by what the
    // couplings and supports resist, y_s / C with C ~ 5.7e-6 m/N >> 1/k_m, so the deviation is
    // of order 1/(k_m C) = 6e-4 (estimate). Measured: 1.17e-3 (sinusoidal y_s), 5.6e-3 (the
    // deck's rectangular wave, whose 18th harmonic meets the rolling mode); limit 2 %. The
    // encoder TE y = r1 th1 - r2 th2 misses the lateral part (5.6 % at 16 Hz, see
    // quasi_static_limit_dynamic_te_tends_to_static_te and docs/DTE.md 6.3).
    let p = deck("thesis-steel.toml");
    let w0 = p.mesh_load_n(40.0);
    for exc in [
        sinusoidal_excitation(64, 1e-6, w0, 3e8),
        excitation_for(&p).unwrap().at_load(w0),
    ] {
        let sim = Simulator::new(p.clone(), exc.clone(), SolverSettings::default());
        let model = sim.model(&DynEffects::default());
        let sol = periodic_at(&model, &exc, 0.5);
        let d = rel_to_static(&sol.delta_m, &exc.y_s_m);
        eprintln!("mesh deflection at 0.5 Hz: rms(delta - y_s)/rms(y_s) = {d:.3e}");
        assert!(d < 0.02, "{d}");
        let h = |x: &[f64]| dsp::order_component(x, 1.0, 32.0).amplitude;
        let ratio = h(&sol.delta_m) / h(&exc.y_s_m);
        assert!((ratio - 1.0).abs() < 0.02, "{ratio}");
        // And the limit is approached: at 0.05 Hz the encoder TE too (below the 6.3 Hz
        // flywheel mode the drive train follows).
        let slow = periodic_at(&model, &exc, 0.05);
        // (Sinusoidal case only: the rectangular wave's harmonics reach the 34-59 Hz coupling
        // modes even at 0.05 Hz.)
        if exc.k_m_n_per_m.iter().all(|k| *k == exc.k_m_n_per_m[0]) {
            let y = rel_to_static(&slow.te_m, &exc.y_s_m);
            assert!(y < 0.02, "{y}");
        }
    }
}

#[test]
fn static_te_solver_tables_drive_the_dynamic_model() {
    // Issue 6 build: y_s(theta) and k_m(theta) come from the loaded static TE solver of issue 5
    // (decks/dte/thesis-steel-rig.toml -> decks/rigs/thesis-steel-32-32.toml, with its flank
    // errors). The excitation must carry the solver's tooth-mesh harmonic (the only change is
    // the deck's r1 = 46.3 mm against the geometry's 46.290 mm: 2e-4) and is recomputed at the
    // run torque.
    use gearfe::gear::ste::{EvalOptions, SteModel, SteOptions};
    let p = deck("thesis-steel-rig.toml");
    let rig = gearfe::gear::Rig::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/rigs/thesis-steel-32-32.toml"),
    )
    .unwrap();
    let sm = SteModel::new(&rig, &SteOptions::default()).unwrap();
    for torque in [40.0, 70.0] {
        let exc = gearfe::gear::dynamic::simulate::excitation_for_torque(&p, torque).unwrap();
        // Same mesh load W0 = T / r1(deck) (the harmonic is load sensitive near 40 N m, where
        // the flank errors partly cancel the elastic part: 2.5e-3 per 2e-4 of load).
        let t_rig = p.mesh_load_n(torque) * rig.geometry.pinion.base_radius_m;
        let st = sm
            .evaluate(t_rig, &rig.all_effects(), &EvalOptions::fast())
            .unwrap();
        assert_eq!(exc.len(), st.theta_rad.len());
        assert_eq!(exc.y_s_m, st.approach_m);
        assert_eq!(exc.k_m_n_per_m, st.k_tangent_n_per_m);
        let h_exc = dsp::order_component(&exc.static_te_arcsec(p.pinion_base_radius_m), 1.0, 32.0)
            .amplitude;
        let h_ste = st.mesh_harmonic_arcsec(1);
        assert!(((h_exc - h_ste) / h_ste).abs() < 3e-4, "{h_exc} vs {h_ste}");
        assert!(((exc.mean_stiffness() - st.mean_stiffness()) / st.mean_stiffness()).abs() < 1e-12);
        // A run at 4 Hz below resonance amplifies the static harmonic mildly.
        let sim = Simulator::new(p.clone(), exc, SolverSettings::default());
        let r = run(&sim, 4.0, torque, &DynEffects::default());
        let ratio = r.mesh_harmonic(1).amplitude / r.static_mesh_harmonic(1).amplitude;
        assert!(ratio > 0.9 && ratio < 1.5, "{torque} N m: {ratio}");
    }
}
