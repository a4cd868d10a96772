//! `gearfe gearbox`: generate the overall gearbox deck (thesis ch. 4), solve its modes,
//! classify them, draw the Campbell diagram, extract the bearing-support stiffness and put it
//! into the 12-DOF parameter file (`docs/GEARBOX.md`).

use super::{CliError, Outcome};
use crate::gear::gearbox::{
    analysis::ModeClass,
    study::{self, THESIS_FE_HZ, THESIS_MEASURED_HZ},
    DeckOptions, GearboxConfig,
};
use crate::plot::{Figure, Panel, Series, Style};
use clap::Args;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct GearboxArgs {
    /// Gearbox file (gearfe-gearbox/1 TOML; decks/gearbox/gearbox.toml is the default casing).
    pub input: PathBuf,
    /// Output folder (deck, modes, plots, support stiffness), replaced as a whole (default:
    /// out/gearbox/<gearbox file name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the deck only (no analysis).
    #[arg(long)]
    pub deck_only: bool,
    /// Replace GENELs by CELAS springs and CQUAD8 by CQUAD4 (the peer deck; MYSTRAN ignores
    /// GENEL).
    #[arg(long)]
    pub celas: bool,
    /// Also run the parametric study (plate thickness, mount stiffness, weld pattern).
    #[arg(long)]
    pub study: bool,
    /// 12-DOF parameter file the support stiffness is put into (default: the thesis steel set
    /// built in, decks/dte/thesis-steel.toml).
    #[arg(long)]
    pub dte: Option<PathBuf>,
}

fn e(x: impl std::fmt::Display) -> CliError {
    CliError::new(format!("error: {x}"))
}

const THESIS_STEEL: &str = include_str!("../../decks/dte/thesis-steel.toml");

fn write(path: &Path, text: &str) -> Result<(), CliError> {
    crate::fsio::write_file(path, text.as_bytes())?;
    Ok(())
}

pub fn run(args: &GearboxArgs) -> Result<Outcome, CliError> {
    let set = crate::fsio::OutputSet::for_command(args.out.as_deref(), "gearbox", &args.input)?;
    let final_out = set.final_dir().to_path_buf();
    let out = set.dir();
    let mut cfg = GearboxConfig::read(&args.input)?;
    if args.celas {
        cfg.analysis.genel_as_celas = true;
    }
    let opt = DeckOptions {
        genel_as_celas: cfg.analysis.genel_as_celas,
        ..Default::default()
    };
    let stem = if opt.genel_as_celas {
        "gearbox-celas"
    } else {
        "gearbox"
    };
    if args.deck_only {
        let deck = crate::gear::gearbox::generate(&cfg, opt);
        let path = out.join(format!("{stem}.bdf"));
        write(&path, &deck.text)?;
        set.commit()?;
        println!(
            "wrote {} ({} grids, {} elements)",
            final_out.join(format!("{stem}.bdf")).display(),
            deck.n_grids,
            deck.n_elements
        );
        return Ok(Outcome::Success);
    }
    let (run, asm) = study::modal(&cfg, opt).map_err(e)?;
    let deck_path = out.join(format!("{stem}.bdf"));
    write(&deck_path, &run.deck.text)?;

    // Modes table.
    let mut txt = String::new();
    let _ = writeln!(
        txt,
        "# gearfe gearbox modes: {} ({} grids, {} elements, {} free DOF, {} Lanczos steps)",
        cfg.name, run.deck.n_grids, run.deck.n_elements, run.n_free, run.eigen.steps
    );
    let _ = writeln!(
        txt,
        "# Sturm check: {} eigenvalues below the bound, {} found ({}); max residual {:.1e}",
        run.eigen.sturm.0,
        run.eigen.sturm.1,
        if run.eigen.sturm_passed() {
            "passed"
        } else {
            "FAILED"
        },
        run.eigen.max_residual
    );
    let _ = writeln!(
        txt,
        "# mode  freq_hz  class  strain-energy fractions (largest parts)"
    );
    let mut csv = String::from("mode,freq_hz,class,kinetic_casing,kinetic_shafts_gears");
    let parts = [
        "front_plate",
        "back_plate",
        "side_plate_y0",
        "side_plate_y1",
        "base_plate",
        "top_plate",
        "boss",
        "patch",
        "shaft",
        "bearing",
        "mesh",
        "mount",
        "coupling",
        "arm",
    ];
    for p in parts {
        let _ = write!(csv, ",strain_{p}");
    }
    csv.push('\n');
    for m in &run.modes {
        let mut top: Vec<(&&str, &f64)> = m.strain.iter().collect();
        top.sort_by(|a, b| b.1.total_cmp(a.1));
        let tops: Vec<String> = top
            .iter()
            .take(3)
            .map(|(k, v)| format!("{k} {:.2}", v))
            .collect();
        let _ = writeln!(
            txt,
            "{:>4} {:>9.2}  {:<12} {}",
            m.mode,
            m.freq_hz,
            m.class.name(),
            tops.join(", ")
        );
        let _ = write!(
            csv,
            "{},{:.6},{},{:.4},{:.4}",
            m.mode,
            m.freq_hz,
            m.class.name(),
            m.kinetic_casing,
            m.kinetic_shafts_gears
        );
        for p in parts {
            let _ = write!(csv, ",{:.4}", m.strain.get(p).copied().unwrap_or(0.0));
        }
        csv.push('\n');
    }
    let firsts = [
        run.first(ModeClass::CasingPlate),
        run.first(ModeClass::Shaft),
        run.first(ModeClass::Twist),
    ];
    let _ = writeln!(txt, "\n# thesis table 4.1 (FE / measured) vs gearfe");
    for (k, name) in ["casing plate", "shaft", "twist"].iter().enumerate() {
        match firsts[k] {
            Some(f) => {
                let _ = writeln!(
                    txt,
                    "{name:<13} thesis {:>5.0} / {:>5.0} Hz  gearfe {:>7.1} Hz  ({:+.1} % / {:+.1} %)",
                    THESIS_FE_HZ[k],
                    THESIS_MEASURED_HZ[k],
                    f,
                    100.0 * (f / THESIS_FE_HZ[k] - 1.0),
                    100.0 * (f / THESIS_MEASURED_HZ[k] - 1.0)
                );
            }
            None => {
                let _ = writeln!(
                    txt,
                    "{name:<13} not among the first {} modes",
                    cfg.analysis.modes
                );
            }
        }
    }
    let _ = writeln!(
        txt,
        "# times: assembly {:.3} s, modes {:.3} s",
        run.assemble_s, run.eigen_s
    );
    write(&out.join(format!("{stem}-modes.txt")), &txt)?;
    write(&out.join(format!("{stem}-modes.csv")), &csv)?;
    let json = serde_json::json!({
        "format": "gearfe-gearbox-modes/1",
        "name": cfg.name,
        "units": {"freq": "Hz"},
        "grids": run.deck.n_grids,
        "elements": run.deck.n_elements,
        "cards": run.deck.cards,
        "free_dofs": run.n_free,
        "modes": run.modes,
        "first_casing_plate_hz": firsts[0],
        "first_shaft_hz": firsts[1],
        "first_twist_hz": firsts[2],
        "sturm_count": run.eigen.sturm.0,
        "sturm_found": run.eigen.sturm.1,
        "sturm_passed": run.eigen.sturm_passed(),
        "max_residual": run.eigen.max_residual,
        "assemble_s": run.assemble_s,
        "eigen_s": run.eigen_s,
    });
    write(
        &out.join(format!("{stem}-modes.json")),
        &serde_json::to_string_pretty(&json).map_err(e)?,
    )?;
    print!("{txt}");

    // Campbell diagram: tooth-mesh harmonics vs pinion speed over the natural frequencies.
    let z = cfg.analysis.pinion_teeth as f64;
    let smax = cfg.analysis.max_shaft_speed_hz;
    let fmax = run
        .modes
        .iter()
        .map(|m| m.freq_hz)
        .fold(0.0, f64::max)
        .max(z * smax);
    let mut panel = Panel::new(
        format!(
            "Campbell diagram: {} (tooth-mesh harmonics vs natural frequencies)",
            cfg.name
        ),
        "pinion shaft speed [Hz]",
        "frequency [Hz]",
    )
    .x_range(0.0, smax)
    .y_range(0.0, fmax * 1.05);
    for h in 1..=cfg.analysis.harmonics {
        let hf = h as f64;
        panel = panel.with(Series::line(
            format!("{h} x mesh ({} x {z} x n)", h),
            vec![0.0, smax],
            vec![0.0, hf * z * smax],
        ));
    }
    for class in [
        ModeClass::CasingPlate,
        ModeClass::Shaft,
        ModeClass::Twist,
        ModeClass::Mount,
        ModeClass::Coupling,
        ModeClass::Mesh,
    ] {
        let fs: Vec<f64> = run
            .modes
            .iter()
            .filter(|m| m.class == class)
            .map(|m| m.freq_hz)
            .collect();
        if fs.is_empty() {
            continue;
        }
        // Each natural frequency as a horizontal row of points across the speed range.
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for f in &fs {
            for i in 0..=24 {
                xs.push(smax * i as f64 / 24.0);
                ys.push(*f);
            }
        }
        panel = panel.with(
            Series::line(format!("{} modes", class.name()), xs, ys).with_style(Style::Points),
        );
    }
    let fig = Figure::single(panel);
    crate::plot::write_svg(&fig, &out.join(format!("{stem}-campbell.svg")))?;
    // Coincidences: shaft speeds where a harmonic hits a mode within the speed range.
    let mut coin = String::from("# harmonic,mode,class,freq_hz,pinion_speed_hz\n");
    for h in 1..=cfg.analysis.harmonics {
        for m in &run.modes {
            let n = m.freq_hz / (h as f64 * z);
            if n <= smax {
                let _ = writeln!(
                    coin,
                    "{h},{},{},{:.3},{:.4}",
                    m.mode,
                    m.class.name(),
                    m.freq_hz,
                    n
                );
            }
        }
    }
    write(&out.join(format!("{stem}-campbell.csv")), &coin)?;

    // VTK of the modes.
    let vtk = vtk_modes(&asm, &run);
    write(&out.join(format!("{stem}-modes.vtk")), &vtk)?;

    if opt.genel_as_celas {
        return Ok(Outcome::Success);
    }
    // Bearing-support stiffness and the 12-DOF model.
    let sup = study::support(&cfg).map_err(e)?;
    let (base_path, base_text) = match &args.dte {
        Some(p) => (
            p.clone(),
            std::fs::read_to_string(p)
                .map_err(|x| e(format!("cannot read {}: {x}", p.display())))?,
        ),
        None => (
            PathBuf::from("decks/dte/thesis-steel.toml"),
            THESIS_STEEL.to_string(),
        ),
    };
    let variants = study::dte_variants(&cfg, &sup, &base_path, &base_text).map_err(e)?;
    if let Some(v) = variants.first() {
        write(&out.join("dte-support.toml"), &v.check.toml)?;
    }
    let json = serde_json::json!({
        "format": "gearfe-gearbox-support/1",
        "units": {"stiffness": "N/m", "compliance": "m/N", "freq": "Hz"},
        "support": sup,
        "dte": variants,
        "appendix_i_in_phase_lateral_hz": study::APPENDIX_I_LATERAL_HZ,
    });
    write(
        &out.join("support.json"),
        &serde_json::to_string_pretty(&json).map_err(e)?,
    )?;
    println!(
        "bearing support stiffness along the line of action [N/m]: mesh-load pattern {:.4e}; one bearing through the mounts {:.4e}; one bearing, pads fixed {:.4e}",
        sup.through_mounts.mean_mesh_load_n_per_m,
        sup.through_mounts.mean_direct_n_per_m,
        sup.rigid_mounts.mean_direct_n_per_m
    );
    println!("12-DOF model with these k_b (appendix I in-phase lateral: 287.18 Hz):");
    for v in &variants {
        let d = &v.check;
        println!(
            "  k_b {:.3e}, k_sh {:.3e} ({}): in-phase lateral {} Hz, TE mode {} Hz  [{}]",
            d.bearing_support_n_per_m,
            d.shaft_bending_n_per_m,
            v.shaft_spring,
            d.in_phase_lateral_hz
                .map_or("-".into(), |f| format!("{f:.1}")),
            d.te_mode_hz.map_or("-".into(), |f| format!("{f:.1}")),
            v.support_case
        );
    }
    if args.study {
        let rows = study::parametric(&cfg).map_err(e)?;
        let mut t =
            String::from("parameter,value,casing_plate_hz,shaft_hz,twist_hz,first_mount_hz\n");
        let f = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.2}"));
        for r in &rows {
            let _ = writeln!(
                t,
                "{},{},{},{},{},{}",
                r.parameter,
                r.value,
                f(r.casing_plate_hz),
                f(r.shaft_hz),
                f(r.twist_hz),
                f(r.first_mount_hz)
            );
        }
        write(&out.join("study.csv"), &t)?;
        print!("{t}");
    }
    set.commit()?;
    println!("outputs in {}", final_out.display());
    Ok(Outcome::Success)
}

/// VTK of the modes through `output::vtk` (basic-frame translations per mode).
fn vtk_modes(a: &crate::gear::gearbox::analysis::Assembled, run: &study::ModalRun) -> String {
    let fields: Vec<(String, Vec<[f64; 3]>)> = run
        .modes
        .iter()
        .zip(&run.eigen.vectors)
        .map(|(m, phi)| {
            let u = a.dofs.expand_g(phi);
            (
                format!(
                    "mode{}_{:.1}Hz_{}",
                    m.mode,
                    m.freq_hz,
                    m.class.name().replace(' ', "_")
                ),
                crate::output::vtk::basic_translations(&a.model, &a.dofs, &u),
            )
        })
        .collect();
    let pv: Vec<crate::output::vtk::PointVectors> = fields
        .iter()
        .map(|(name, v)| crate::output::vtk::PointVectors {
            name: name.clone(),
            values: v,
        })
        .collect();
    crate::output::vtk::render(&a.model, "gearfe gearbox modes (m, mass-normalised)", &pv)
}
