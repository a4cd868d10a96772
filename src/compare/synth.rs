//! Hidden-effect test generator: records made by the engine's own static model with one effect
//! switched on at random (realistic ranges), a model-form perturbation (mesh stiffness off by
//! 10-20 %, so calibration is needed), encoder errors at shaft orders 1-3 and coloured noise.
//! Used by `tests/diagnose.rs` to measure how often `diagnose` names the hidden effect.

use crate::formats::te_record::{Source, TeRecord};
use crate::gear::effects::{EncoderHarmonic, SplitMix64};
use crate::gear::{Effect, EffectKind, EvalOptions, Rig, SteModel, SteOptions, Wheel, WheelSel};

/// Effects the generator hides (see docs/DIAGNOSIS.md for the ones left out and why).
/// `torque_fluctuation` only on soft (nylon) rigs: in static steel records its quasi-static
/// TE (fraction x the elastic deflection, ~0.1 arcsec) is below the noise.
pub const HIDDEN: [EffectKind; 10] = [
    EffectKind::EccentricityPinion,
    EffectKind::EccentricityGear,
    EffectKind::PitchErrorRandom,
    EffectKind::ProfileSlope,
    EffectKind::ProfileCurvature,
    EffectKind::TipRelief,
    EffectKind::LeadCrowning,
    EffectKind::Misalignment,
    EffectKind::ToothDamage,
    EffectKind::TorqueFluctuation,
];

/// One generated case.
#[derive(Clone, Debug)]
pub struct Synth {
    pub effect: Option<Effect>,
    /// Name and true value of the effect's main parameter (pitch errors: the realised RMS of
    /// the single pitch deviations).
    pub main: Option<(&'static str, f64)>,
    /// Applied model-form stiffness factor.
    pub stiffness_factor: f64,
    /// RMS [arcsec] of the effect's TE that no stiffness calibration can absorb (over the
    /// records), and how many draws were rejected as invisible (below the noise RMS).
    pub visible_rms_arcsec: f64,
    pub redraws: usize,
    pub records: Vec<TeRecord>,
}

/// Draw one hidden effect of `kind` with realistic parameters.
pub fn draw(kind: EffectKind, z1: u32, rng: &mut SplitMix64) -> (Effect, &'static str, f64) {
    let u = |rng: &mut SplitMix64, a: f64, b: f64| a + (b - a) * rng.uniform();
    let sign = |rng: &mut SplitMix64| if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
    let ph = |rng: &mut SplitMix64| u(rng, -std::f64::consts::PI, std::f64::consts::PI);
    match kind {
        EffectKind::EccentricityPinion => {
            let a = u(rng, 5e-6, 30e-6);
            (
                Effect::EccentricityPinion {
                    amplitude_m: a,
                    phase_rad: ph(rng),
                },
                "amplitude_m",
                a,
            )
        }
        EffectKind::EccentricityGear => {
            let a = u(rng, 5e-6, 30e-6);
            (
                Effect::EccentricityGear {
                    amplitude_m: a,
                    phase_rad: ph(rng),
                },
                "amplitude_m",
                a,
            )
        }
        EffectKind::PitchErrorRandom => {
            let std = u(rng, 2e-6, 6e-6);
            let single: Vec<f64> = (0..z1).map(|_| std * rng.normal()).collect();
            let mean = single.iter().sum::<f64>() / z1 as f64;
            let realised =
                (single.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / z1 as f64).sqrt();
            (
                Effect::PitchErrorRandom {
                    std_m: std,
                    wheel: WheelSel::Pinion,
                    seed: 1,
                    values_m: Some(single),
                },
                "std_m",
                realised,
            )
        }
        EffectKind::ProfileSlope => {
            let d = sign(rng) * u(rng, 4e-6, 12e-6);
            let w = if rng.uniform() < 0.5 {
                WheelSel::Pinion
            } else {
                WheelSel::Gear
            };
            (
                Effect::ProfileSlope {
                    deviation_m: d,
                    wheel: w,
                    per_tooth_m: None,
                },
                "deviation_m",
                d,
            )
        }
        EffectKind::ProfileCurvature => {
            let f = sign(rng) * u(rng, 3e-6, 10e-6);
            (
                Effect::ProfileCurvature {
                    fullness_m: f,
                    wheel: WheelSel::Pinion,
                    per_tooth_m: None,
                },
                "fullness_m",
                f,
            )
        }
        EffectKind::TipRelief => {
            let a = u(rng, 6e-6, 20e-6);
            (
                Effect::TipRelief {
                    amount_m: a,
                    start_roll_fraction: 0.6,
                    wheel: WheelSel::Both,
                    shape: Default::default(),
                },
                "amount_m",
                a,
            )
        }
        EffectKind::LeadCrowning => {
            // Below ~15 um on these rigs crowning changes TE by less than the noise.
            let a = u(rng, 15e-6, 40e-6);
            (
                Effect::LeadCrowning {
                    amount_m: a,
                    wheel: WheelSel::Both,
                },
                "amount_m",
                a,
            )
        }
        EffectKind::Misalignment => {
            let s = u(rng, 3e-4, 1.5e-3);
            (
                Effect::Misalignment {
                    slope_m_per_m: s,
                    centre_slope_m_per_m: 0.0,
                },
                "slope_m_per_m",
                s,
            )
        }
        EffectKind::ToothDamage => {
            let l = u(rng, 0.25, 0.6);
            let t = (rng.uniform() * z1 as f64).floor() as u32 % z1;
            (
                Effect::ToothDamage {
                    tooth_index: t,
                    stiffness_loss: l,
                    wheel: WheelSel::Pinion,
                },
                "stiffness_loss",
                l,
            )
        }
        _ => {
            let f = u(rng, 0.02, 0.06);
            (
                Effect::TorqueFluctuation {
                    fraction: f,
                    phase_rad: ph(rng),
                    order: 1.0,
                    shaft: Wheel::Pinion,
                },
                "fraction",
                f,
            )
        }
    }
}

/// Generate one case: `kind` hidden (None: no effect) on `rig` at the given loads (static,
/// slow-roll records, `npm` samples per mesh, one basic period each).
pub fn generate(
    rig: &Rig,
    model: &SteModel,
    kind: Option<EffectKind>,
    seed: u64,
    loads: &[f64],
    noise_rms_arcsec: f64,
) -> Result<Synth, String> {
    let mut rng = SplitMix64(seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0x1234_5678);
    let z1 = rig.geometry.pinion.teeth;
    let z2 = rig.geometry.gear.teeth;
    let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
    let factor = 1.0 + sign * (0.10 + 0.10 * rng.uniform());
    let base = rig.all_effects();
    let eval = |fx: &[Effect], t: f64, s: f64| -> Result<Vec<f64>, String> {
        let mut v = model
            .evaluate(
                t,
                fx,
                &EvalOptions {
                    stiffness_scale: s,
                    detail: false,
                    quasi_static_torque: true,
                    parallel: false,
                    ..Default::default()
                },
            )
            .map_err(|e| e.to_string())?
            .te_arcsec;
        super::demean(&mut v);
        Ok(v)
    };
    // Part of an effect's TE that a stiffness calibration cannot absorb.
    let visible = |e: &Effect| -> Result<f64, String> {
        let mut fx = base.clone();
        fx.push(e.clone());
        let with: Vec<Vec<f64>> = loads
            .iter()
            .map(|&t| eval(&fx, t, factor))
            .collect::<Result<_, _>>()?;
        let mut bad = None;
        let cost = |l: f64| -> f64 {
            let mut c = 0.0;
            let mut n = 0usize;
            for (w, &t) in with.iter().zip(loads) {
                match eval(&base, t, l.exp()) {
                    Ok(v) => {
                        c += w.iter().zip(&v).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
                        n += v.len();
                    }
                    Err(e) => {
                        bad.get_or_insert(e);
                        return f64::INFINITY;
                    }
                }
            }
            c / n.max(1) as f64
        };
        let (_, c) = super::diagnose::golden_pub(cost, factor.ln() - 0.6, factor.ln() + 0.6, 20);
        if let Some(e) = bad {
            return Err(e);
        }
        Ok(c.sqrt())
    };
    let mut redraws = 0;
    let mut vis = 0.0;
    let (effect, main) = match kind {
        Some(k) => {
            let mut out = None;
            for _ in 0..40 {
                let (e, n, v) = draw(k, z1, &mut rng);
                vis = visible(&e)?;
                if vis >= noise_rms_arcsec {
                    out = Some((e, n, v));
                    break;
                }
                redraws += 1;
            }
            let (e, n, v) =
                out.ok_or_else(|| format!("{}: no draw is visible above the noise", k.name()))?;
            (Some(e), Some((n, v)))
        }
        None => (None, None),
    };
    // Encoder errors of each shaft, orders 1-3 (same in every record: load-independent).
    let enc: Vec<Effect> = [Wheel::Pinion, Wheel::Gear]
        .iter()
        .map(|&sh| Effect::EncoderError {
            shaft: sh,
            harmonics: [1.5, 0.8, 0.4]
                .iter()
                .enumerate()
                .map(|(k, &a)| EncoderHarmonic {
                    order: k as f64 + 1.0,
                    amplitude_arcsec: a * rng.uniform(),
                    phase_rad: std::f64::consts::TAU * rng.uniform(),
                })
                .collect(),
        })
        .collect();
    let mut fx = rig.all_effects();
    if let Some(e) = &effect {
        fx.push(e.clone());
    }
    let mut records = Vec::new();
    for &t in loads {
        let r = model
            .evaluate(
                t,
                &fx,
                &EvalOptions {
                    stiffness_scale: factor,
                    detail: false,
                    quasi_static_torque: true,
                    parallel: false,
                    ..Default::default()
                },
            )
            .map_err(|e| e.to_string())?;
        let mut te = r.te_arcsec.clone();
        crate::gear::effects::apply_measurement_effects(
            &enc,
            &r.theta_rad,
            z2 as f64 / z1 as f64,
            &mut te,
        );
        // Coloured noise: first-order low-pass of white noise, scaled to the wanted RMS.
        let mut w = 0.0;
        let raw: Vec<f64> = (0..te.len())
            .map(|_| {
                w = 0.7 * w + rng.normal();
                w
            })
            .collect();
        let m = raw.iter().sum::<f64>() / raw.len() as f64;
        let rms = (raw.iter().map(|v| (v - m).powi(2)).sum::<f64>() / raw.len() as f64).sqrt();
        for (v, nz) in te.iter_mut().zip(&raw) {
            *v += noise_rms_arcsec * (nz - m) / rms.max(1e-300);
        }
        records.push(TeRecord {
            pinion_teeth: z1,
            gear_teeth: z2,
            pinion_speed_hz: 0.0,
            pinion_torque_nm: t,
            source: Some(Source::Simulated),
            encoders: None,
            note: Some(format!("hidden-effect case seed {seed}")),
            extra: Vec::new(),
            pinion_angle_rad: r.theta_rad.clone(),
            te_arcsec: te,
        });
    }
    Ok(Synth {
        effect,
        main,
        stiffness_factor: factor,
        visible_rms_arcsec: vis,
        redraws,
        records,
    })
}

/// The model used to generate (and later diagnose) cases: the rig at `npm` points per mesh.
pub fn model_for(rig: &Rig, npm: usize) -> Result<SteModel, String> {
    SteModel::new(
        rig,
        &SteOptions {
            positions_per_mesh: Some(npm),
            ..Default::default()
        },
    )
    .map_err(|e| e.to_string())
}
