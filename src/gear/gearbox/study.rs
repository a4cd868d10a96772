//! The gearbox runs behind `gearfe gearbox`: modes of the assembly, bearing-support stiffness,
//! its use in the 12-DOF model, and the parametric study.

use super::analysis::{self, AnalysisError, Assembled, EigenSolution, GearboxMode, ModeClass};
use super::config::GearboxConfig;
use super::generate::{generate, DeckOptions, GearboxDeck};
use crate::gear::dynamic::{
    effects::DynEffects, modal, model::Model as DynModel, params::DynParams,
};
use std::path::Path;
use std::time::Instant;

/// Table 4.1 of the thesis: FE and measured frequencies [Hz] of the first casing-plate, shaft
/// and twist modes.
pub const THESIS_FE_HZ: [f64; 3] = [279.0, 325.0, 387.0];
pub const THESIS_MEASURED_HZ: [f64; 3] = [292.0, 339.0, 376.0];
/// Appendix I: the 12-DOF model's in-phase (shaft-bending) lateral mode, steel, no collars.
pub const APPENDIX_I_LATERAL_HZ: f64 = 287.18;

/// Modes of one deck.
pub struct ModalRun {
    pub deck: GearboxDeck,
    pub modes: Vec<GearboxMode>,
    pub eigen: EigenSolution,
    pub n_free: usize,
    /// Wall-clock seconds: assembly, eigen-solution (incl. classification).
    pub assemble_s: f64,
    pub eigen_s: f64,
}

impl ModalRun {
    /// Frequency of the first mode of `class` [Hz].
    pub fn first(&self, class: ModeClass) -> Option<f64> {
        first_of(&self.modes, class)
    }
}

pub fn first_of(modes: &[GearboxMode], class: ModeClass) -> Option<f64> {
    modes.iter().find(|m| m.class == class).map(|m| m.freq_hz)
}

/// Generate, assemble and solve the modes; returns the assembled model too (for VTK).
pub fn modal(
    cfg: &GearboxConfig,
    opt: DeckOptions,
) -> Result<(ModalRun, Assembled), AnalysisError> {
    let deck = generate(cfg, opt);
    let t0 = Instant::now();
    let a = analysis::assemble("gearbox.bdf", &deck.text)?;
    let assemble_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let (modes, eigen) = analysis::modes(&a, &deck, cfg.analysis.modes)?;
    let eigen_s = t1.elapsed().as_secs_f64();
    let n_free = a.dofs.n_f();
    Ok((
        ModalRun {
            deck,
            modes,
            eigen,
            n_free,
            assemble_s,
            eigen_s,
        },
        a,
    ))
}

/// Support stiffness with elastic mounts (as built) and with the pads fixed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SupportRun {
    pub through_mounts: analysis::SupportStiffness,
    pub rigid_mounts: analysis::SupportStiffness,
}

pub fn support(cfg: &GearboxConfig) -> Result<SupportRun, AnalysisError> {
    let one = |rigid: bool| -> Result<analysis::SupportStiffness, AnalysisError> {
        let deck = generate(
            cfg,
            DeckOptions {
                casing_only: true,
                rigid_mounts: rigid,
                genel_as_celas: false,
            },
        );
        let a = analysis::assemble("gearbox-casing.bdf", &deck.text)?;
        analysis::support_stiffness(&a, &deck, cfg.shafts.gear_position)
    };
    Ok(SupportRun {
        through_mounts: one(false)?,
        rigid_mounts: one(true)?,
    })
}

/// Shaft bending spring of the 12-DOF model from the FE shaft: the stiffness at the gear of a
/// simply supported beam, k = 3 E I L / (a^2 b^2), split into two springs k/2 (two-sided
/// form, one per bearing) [N/m].
pub fn shaft_bending_two_sided(cfg: &GearboxConfig) -> f64 {
    let d = cfg.shafts.diameter_m;
    let ei = cfg.casing.youngs_modulus_pa * std::f64::consts::PI * d.powi(4) / 64.0;
    let l = cfg.casing.length_x_m;
    let a = cfg.shafts.gear_position * l;
    let b = l - a;
    3.0 * ei * l / (a * a * b * b) / 2.0
}

/// The extracted support stiffness in the 12-DOF model.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DteCheck {
    pub bearing_support_n_per_m: f64,
    pub shaft_bending_n_per_m: f64,
    /// In-phase lateral (shaft-bending) mode [Hz] and the TE-excited rolling mode [Hz].
    pub in_phase_lateral_hz: Option<f64>,
    pub te_mode_hz: Option<f64>,
    /// All 12 frequencies [Hz].
    pub frequencies_hz: Vec<f64>,
    /// The parameter file (gearfe-dte/1) with these values.
    pub toml: String,
}

fn replace_key(text: &str, key: &str, value: f64, note: &str) -> String {
    text.lines()
        .map(|l| {
            if l.trim_start().starts_with(key) && l.contains('=') {
                format!("{key} = {value:.4e}   # {note}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// Put `kb` (and optionally the FE shaft spring) into the 12-DOF parameter file `base` and
/// compute its modes.
pub fn dte_check(
    base_path: &Path,
    base_text: &str,
    kb: f64,
    ksh: Option<f64>,
    source: &str,
) -> Result<DteCheck, AnalysisError> {
    let mut text = replace_key(
        base_text,
        "bearing_support_n_per_m",
        kb,
        &format!("kb from the gearbox FE model ({source})"),
    );
    if let Some(k) = ksh {
        text = replace_key(
            &text,
            "shaft_bending_n_per_m",
            k,
            "ksh from the FE shaft (3EIL/(a^2 b^2)/2)",
        );
    }
    let text = text.replacen("name = \"", "name = \"gearbox FE supports: ", 1);
    let p = DynParams::parse(base_path, &text)
        .map_err(|e| AnalysisError(format!("12-DOF parameter file: {e}")))?;
    let m = DynModel::new(&p, &DynEffects::default());
    let modes = modal::modes(&m).map_err(|e| AnalysisError(e.to_string()))?;
    Ok(DteCheck {
        bearing_support_n_per_m: kb,
        shaft_bending_n_per_m: p.shaft_bending_n_per_m,
        in_phase_lateral_hz: modal::class_freqs(&modes, modal::ModeClass::InPhaseLateral)
            .first()
            .copied(),
        te_mode_hz: modal::te_mode(&modes).map(|m| m.freq_hz),
        frequencies_hz: modes.iter().map(|m| m.freq_hz).collect(),
        toml: text,
    })
}

/// One row of the parametric study.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StudyRow {
    pub parameter: String,
    pub value: String,
    pub casing_plate_hz: Option<f64>,
    pub shaft_hz: Option<f64>,
    pub twist_hz: Option<f64>,
    pub first_mount_hz: Option<f64>,
}

/// Plate thickness (x0.8, x1.2), mount stiffness (x0.5, x2) and weld pattern (continuous,
/// none) around `cfg`.
pub fn parametric(cfg: &GearboxConfig) -> Result<Vec<StudyRow>, AnalysisError> {
    let mut cases: Vec<(String, String, GearboxConfig)> =
        vec![("baseline".into(), "-".into(), cfg.clone())];
    for f in [0.8, 1.2] {
        let mut c = cfg.clone();
        c.casing.side_plate_thickness_m *= f;
        c.casing.top_plate_thickness_m *= f;
        c.casing.bearing_plate_thickness_m *= f;
        c.casing.base_plate_thickness_m *= f;
        cases.push(("plate thickness".into(), format!("x{f}"), c));
    }
    for f in [0.5, 2.0] {
        let mut c = cfg.clone();
        c.mounts.compression_n_per_m *= f;
        cases.push(("mount stiffness".into(), format!("x{f}"), c));
    }
    for w in ["continuous", "stitch", "none"] {
        if w == cfg.patch.weld {
            continue;
        }
        let mut c = cfg.clone();
        c.patch.weld = w.into();
        cases.push(("weld".into(), w.into(), c));
    }
    let mut rows = Vec::new();
    for (p, v, c) in cases {
        let (r, _) = modal(&c, DeckOptions::default())?;
        rows.push(StudyRow {
            parameter: p,
            value: v,
            casing_plate_hz: r.first(ModeClass::CasingPlate),
            shaft_hz: r.first(ModeClass::Shaft),
            twist_hz: r.first(ModeClass::Twist),
            first_mount_hz: r.first(ModeClass::Mount),
        });
    }
    Ok(rows)
}

/// One support-stiffness variant put into the 12-DOF model.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DteVariant {
    pub support_case: &'static str,
    pub shaft_spring: &'static str,
    pub check: DteCheck,
}

/// The support cases (mesh-load pattern, one bearing through the mounts, one bearing with the
/// pads fixed), each with the FE shaft spring and with the base file's; the first is the one
/// written to the parameter file.
pub fn dte_variants(
    cfg: &GearboxConfig,
    sup: &SupportRun,
    base_path: &Path,
    base_text: &str,
) -> Result<Vec<DteVariant>, AnalysisError> {
    let ksh = shaft_bending_two_sided(cfg);
    let cases: [(&'static str, f64); 3] = [
        (
            "mesh-load pattern (pinion bearings +n, gear bearings -n), through casing and mounts",
            sup.through_mounts.mean_mesh_load_n_per_m,
        ),
        (
            "unit load at one bearing, through casing and mounts",
            sup.through_mounts.mean_direct_n_per_m,
        ),
        (
            "unit load at one bearing, mount pads fixed",
            sup.rigid_mounts.mean_direct_n_per_m,
        ),
    ];
    let mut out = Vec::new();
    for (case, kb) in cases {
        for (label, k) in [
            ("FE shaft 3EIL/(a^2 b^2)/2", Some(ksh)),
            ("base file", None),
        ] {
            out.push(DteVariant {
                support_case: case,
                shaft_spring: label,
                check: dte_check(base_path, base_text, kb, k, case)?,
            });
        }
    }
    Ok(out)
}
