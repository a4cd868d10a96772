//! `gearfe compliance RIG.toml`: tooth compliance from FE (thesis ch. 3). Builds the 3D single
//! tooth + rim model (full ring by default) of each distinct wheel (C_B, one factorization, parallel solves),
//! the 2D plane-strain contact models along the profile (C_c at the design load), writes
//! `tooth-compliance/1` files, the decks and meshes, a summary against ISO 6336 / Weber /
//! Hertz formulas, figures, optionally a mesh-convergence study and a static-TE comparison
//! (analytic vs FE compliance). See `docs/COMPLIANCE.md`.

use super::{CliError, Outcome};
use crate::gear::compliance::{e_star, iso6336, iso_mesh_stiffness, HertzCtx};
use crate::gear::fe_compliance::{self as fe, CutFaceBc, FeSpec, WheelRun};
use crate::gear::rig::Rig;
use crate::gear::ste::{EvalOptions, SteModel, SteOptions};
use crate::gear::Wheel;
use crate::plot::{Figure, Panel, Series, Style};
use clap::Args;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct ComplianceArgs {
    /// Rig / gear-pair file (gearfe-rig/1 TOML, docs/RIG.md).
    pub input: PathBuf,
    /// Load-point grid PROFILExFACE (thesis: 5x7 = 35 points).
    #[arg(long, default_value = "5x7")]
    pub points: String,
    /// Mesh refinement factor (1 = base mesh, ~2.5k elements).
    #[arg(long, default_value_t = 1)]
    pub refine: usize,
    /// Output folder, replaced as a whole (default: out/compliance/<rig name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Which wheel(s): pinion, gear or both (identical wheels are computed once).
    #[arg(long, default_value = "both")]
    pub wheel: String,
    /// Design torque on the pinion for the contact compliance [N m] (default: the rig's
    /// compliance.reference_torque_nm, else its operating torque).
    #[arg(long)]
    pub torque: Option<f64>,
    /// Contact positions along the profile (default: the profile count of --points).
    #[arg(long)]
    pub contact_points: Option<usize>,
    /// Cut-face boundary condition of a rim sector (with --rim-extra-pitches below the full
    /// ring): roller, clamped or free.
    #[arg(long, default_value = "roller")]
    pub bc: String,
    /// Rim depth below the root circle [m] (default: down to the gear data's bore radius).
    #[arg(long)]
    pub rim_depth_m: Option<f64>,
    /// Plain rim on each side of the tooth's pitch sector, in pitches (0 = +-pi/z sector;
    /// default and from (z - 1)/2 up: the closed full ring, no cut faces).
    #[arg(long)]
    pub rim_extra_pitches: Option<f64>,
    /// Unloaded neighbour teeth meshed on each side of the 3D tooth: the summary gives their
    /// deflection under this tooth's loads and the file carries the +-1 rim coupling for the
    /// static TE solver (0: independent teeth; the convergence study always uses 0).
    #[arg(long, default_value_t = 1)]
    pub neighbour_teeth: usize,
    /// Rack tip radius / module (default 0.38, ISO 53 profile A).
    #[arg(long)]
    pub rack_tip_radius_coeff: Option<f64>,
    /// Solve all face loads (no face-width symmetry shortcut).
    #[arg(long)]
    pub no_symmetry: bool,
    /// Mesh-convergence study of C_B over refinement 1..=N (table + plot).
    #[arg(long)]
    pub convergence: Option<usize>,
    /// Skip the static-TE comparison (analytic vs FE compliance).
    #[arg(long)]
    pub no_ste: bool,
    /// Skip figures.
    #[arg(long)]
    pub no_plots: bool,
    /// Print less (no progress bar).
    #[arg(long, short)]
    pub quiet: bool,
}

fn err(m: impl std::fmt::Display) -> CliError {
    CliError::new(format!("error: {m}"))
}

/// Parse `PxF` (e.g. 5x7).
pub fn parse_points(s: &str) -> Result<(usize, usize), String> {
    let (a, b) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("--points {s}: expected PROFILExFACE, e.g. 5x7"))?;
    let p: usize = a
        .trim()
        .parse()
        .map_err(|_| format!("--points {s}: profile count is not a number"))?;
    let f: usize = b
        .trim()
        .parse()
        .map_err(|_| format!("--points {s}: face count is not a number"))?;
    if !(2..=40).contains(&p) || !(1..=40).contains(&f) {
        return Err(format!(
            "--points {s}: expected 2..40 profile and 1..40 face positions"
        ));
    }
    Ok((p, f))
}

fn bar(n: u64, quiet: bool) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(n);
    if let Ok(st) = indicatif::ProgressStyle::with_template(
        "{msg:>14} [{bar:40}] {pos}/{len} solves ({elapsed})",
    ) {
        pb.set_style(st.progress_chars("=> "));
    }
    pb
}

pub fn run(args: &ComplianceArgs) -> Result<Outcome, CliError> {
    let t_all = Instant::now();
    let rig = Rig::load(&args.input)?;
    let (np, nf) = parse_points(&args.points).map_err(err)?;
    if !(1..=6).contains(&args.refine) {
        return Err(err(format!("--refine {}: expected 1..=6", args.refine)));
    }
    let bc = CutFaceBc::parse(&args.bc).ok_or_else(|| {
        err(format!(
            "--bc {}: expected roller, clamped or free",
            args.bc
        ))
    })?;
    let spec = FeSpec {
        n_profile: np,
        n_face: nf,
        refine: args.refine,
        rack_tip_radius_coeff: args
            .rack_tip_radius_coeff
            .unwrap_or(crate::gear::tooth::DEFAULT_RACK_TIP_RADIUS_COEFF),
        rim_depth_m: args.rim_depth_m,
        bc,
        rim_extra_pitches: match args.rim_extra_pitches {
            None => f64::INFINITY,
            Some(p) if p.is_finite() && p >= 0.0 => p,
            Some(p) => {
                return Err(err(format!(
                    "--rim-extra-pitches {p}: expected a number >= 0 (pitches each side)"
                )))
            }
        },
        neighbour_teeth: args.neighbour_teeth,
        use_symmetry: !args.no_symmetry,
    };
    let torque = args
        .torque
        .or(rig.file.compliance.reference_torque_nm)
        .unwrap_or(rig.torque_nm());
    if !(torque.is_finite() && torque > 0.0) {
        return Err(err(format!("--torque {torque}: must be > 0 N m")));
    }
    let nc = args.contact_points.unwrap_or(np);
    if !(2..=40).contains(&nc) {
        return Err(err(format!("--contact-points {nc}: expected 2..=40")));
    }
    // Distinct wheels (same tooth and material -> computed once, file shared).
    let same = {
        let (p, g) = (&rig.file.pinion, &rig.file.gear);
        p.data() == g.data() && rig.pinion_material == rig.gear_material
    };
    let wheels: Vec<Wheel> = match args.wheel.as_str() {
        "pinion" => vec![Wheel::Pinion],
        "gear" => vec![Wheel::Gear],
        "both" if same => vec![Wheel::Pinion],
        "both" => vec![Wheel::Pinion, Wheel::Gear],
        o => return Err(err(format!("--wheel {o}: expected pinion, gear or both"))),
    };
    let set = crate::fsio::OutputSet::for_command(args.out.as_deref(), "compliance", &args.input)?;
    let final_out = set.final_dir().to_path_buf();
    let out = set.dir();
    let name = if rig.file.name.is_empty() {
        "rig".to_string()
    } else {
        rig.file.name.clone()
    };
    let mut runs: Vec<WheelRun> = Vec::new();
    let mut files: Vec<(Wheel, PathBuf)> = Vec::new();
    for &w in &wheels {
        let stem = format!("{name}-{}", w.as_str());
        let deck_p = out.join(format!("{stem}-body.bdf"));
        let mesh_p = out.join(format!("{stem}-mesh.bdf"));
        let pb = bar(fe::solve_count(&spec, nc), args.quiet);
        pb.set_message(w.as_str().to_string());
        let tick = |k: u64| pb.inc(k);
        let run = fe::run_wheel(
            &rig,
            w,
            &spec,
            torque,
            nc,
            (
                &set.shown(&deck_p).display().to_string(),
                &set.shown(&mesh_p).display().to_string(),
            ),
            &tick,
        )
        .map_err(|e| err(format!("{}: {e}", args.input.display())))?;
        pb.finish_and_clear();
        crate::fsio::write_file(&deck_p, run.body.deck.text.as_bytes())?;
        crate::fsio::write_file(&mesh_p, run.body.deck.mesh_text.as_bytes())?;
        crate::fsio::write_file(
            &out.join(format!("{stem}-contact.bdf")),
            run.contact.sample_deck.as_bytes(),
        )?;
        let fp = out.join(format!("{stem}-compliance.json"));
        run.file.write(&fp)?;
        files.push((w, fp));
        runs.push(run);
    }
    let total_s = t_all.elapsed().as_secs_f64();
    // Summary.
    let mut text = String::new();
    let _ = writeln!(
        text,
        "gearfe compliance {}: {np}x{nf} points, refine {}, rim {}, design torque {torque} N m",
        args.input.display(),
        args.refine,
        spec.rim_label(&rig.geometry.pinion)
    );
    let mut summary = serde_json::Map::new();
    for run in &runs {
        let st = &run.body.stats;
        let cs = &run.contact.stats;
        let ps = fe::pitch_summary(&rig, run);
        let _ = writeln!(
            text,
            "{}: 3D {} elements ({} CHEXA, {} CPENTA), {} grids, {} dofs, {} solves; \
             assemble {:.2} s, factor {:.2} s, solves {:.2} s; 2D {} positions, {} elements, {:.2} s factor+solve; wheel total {:.2} s",
            run.wheel.as_str(),
            st.elements,
            st.hexa,
            st.penta,
            st.grids,
            st.dofs,
            st.solves,
            st.assemble_s,
            st.factor_s,
            st.solve_s,
            run.contact.radii_m.len(),
            cs.elements,
            cs.factor_s + cs.solve_s,
            run.seconds
        );
        let _ = writeln!(
            text,
            "  pitch point (r = {:.3} mm): body {:.4e} m^2/N (Weber-type {:.4e}, {:+.1} %), contact {:.4e} m^2/N (Weber {:.4e}, {:+.1} %)",
            ps.radius_m * 1e3,
            ps.fe_body_m2_per_n,
            ps.weber_body_m2_per_n,
            100.0 * (ps.fe_body_m2_per_n / ps.weber_body_m2_per_n - 1.0),
            ps.fe_contact_m2_per_n,
            ps.weber_contact_m2_per_n,
            100.0 * (ps.fe_contact_m2_per_n / ps.weber_contact_m2_per_n - 1.0),
        );
        let b = &run.body;
        let np = b.deck.n_profile;
        // Line-load coupling of each meshed neighbour [response position][load position]
        // [m^2/N], for the text (as % of this tooth's own body compliance at the load
        // position) and the JSON.
        let coupling: Vec<(i32, Vec<Vec<f64>>)> = b
            .cross
            .iter()
            .map(|(off, _)| {
                let m = (0..np)
                    .map(|r| {
                        (0..np)
                            .map(|a| b.cross_line_load(*off, r, a).unwrap_or(f64::NAN))
                            .collect()
                    })
                    .collect();
                (*off, m)
            })
            .collect();
        for (off, m) in &coupling {
            let rows: Vec<String> = (0..np)
                .map(|a| {
                    let own = b.line_load_compliance(a);
                    let v: Vec<String> = (0..np)
                        .map(|r| format!("{:.1}", 100.0 * m[r][a] / own))
                        .collect();
                    v.join(" ")
                })
                .collect();
            let _ = writeln!(
                text,
                "  neighbour {off:+}: deflection of its profile positions (root -> tip) under a line load at each of this tooth's, % of this tooth's own body deflection: {}",
                rows.join(" | ")
            );
        }
        let _ = writeln!(
            text,
            "  single-pair stiffness: FE {:.2} N/(mm um), Weber-type {:.2} ({:+.1} %), ISO c' {:.2} ({:+.1} %), ISO c'_th {:.2} ({:+.1} %); local/body {:.1} %",
            ps.fe_pair_stiffness * 1e-9,
            ps.weber_pair_stiffness * 1e-9,
            100.0 * (ps.fe_pair_stiffness / ps.weber_pair_stiffness - 1.0),
            ps.iso_c_prime * 1e-9,
            100.0 * (ps.fe_pair_stiffness / ps.iso_c_prime - 1.0),
            ps.iso_c_prime_th * 1e-9,
            100.0 * (ps.fe_pair_stiffness / ps.iso_c_prime_th - 1.0),
            100.0 * ps.fe_contact_m2_per_n / ps.fe_body_m2_per_n
        );
        let _ = writeln!(
            text,
            "  contact at {:.1} N/mm per tooth [um]: roll [deg] | a Hertz [mm] | a FE [mm] | h_AB [mm] | FE 2D gap | FE 2D Hertz-p | Weber | Johnson | Palmgren | local/body",
            run.contact.line_load_n_per_m * 1e-3
        );
        for row in contact_rows(&rig, run) {
            let _ = writeln!(
                text,
                "    {:6.2} | {:.4} | {:.4} | {:.3} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.1} %",
                row[0], row[1], row[8], row[2], row[3], row[9], row[4], row[5], row[6], row[7]
            );
        }
        // Line-load quantities by profile position (root -> tip), for users' own load-sharing
        // checks: this tooth's body and contact compliance and, with --neighbour-teeth, each
        // neighbour's [response position][load position] coupling.
        let coupling: serde_json::Map<String, serde_json::Value> = coupling
            .iter()
            .map(|(off, m)| (format!("{off:+}"), serde_json::json!(m)))
            .collect();
        summary.insert(
            run.wheel.as_str().into(),
            serde_json::json!({"pitch": ps, "body_stats": st, "contact_stats": cs,
                "seconds": run.seconds,
                "line_load": {
                    "roll_angle_deg": (0..np).map(|a| b.deck.points[a * b.deck.n_face].roll_angle_deg).collect::<Vec<_>>(),
                    "body_m2_per_n": (0..np).map(|a| b.line_load_compliance(a)).collect::<Vec<_>>(),
                    "contact_roll_angle_deg": &run.contact.roll_angle_deg,
                    "contact_m2_per_n": &run.contact.compliance_m2_per_n,
                    "neighbour_coupling_m2_per_n": coupling,
                }}),
        );
        if !args.no_plots {
            contact_plot(
                &rig,
                run,
                &out.join(format!("{name}-{}-contact.svg", run.wheel.as_str())),
            )?;
        }
    }
    let _ = writeln!(
        text,
        "compliance run total {total_s:.2} s (3D + 2D, all wheels)"
    );
    summary.insert("total_seconds".into(), serde_json::json!(total_s));
    // Static TE with the FE files vs the rig's analytic model.
    if !args.no_ste {
        let pf = files
            .iter()
            .find(|(w, _)| *w == Wheel::Pinion)
            .or(files.first())
            .map(|(_, p)| p.clone());
        let gf = files
            .iter()
            .find(|(w, _)| *w == Wheel::Gear)
            .or(files.first())
            .map(|(_, p)| p.clone());
        if let (Some(pf), Some(gf)) = (pf, gf) {
            let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
            let (a, b, line) = ste_compare(&rig, &abs(&pf), &abs(&gf), rig.torque_nm())
                .map_err(|e| err(format!("static TE with the FE files: {e}")))?;
            text.push_str(&line);
            summary.insert("ste".into(), serde_json::json!({
                "torque_nm": rig.torque_nm(),
                "analytic_mean_stiffness_n_per_m": a.mean_stiffness(),
                "fe_mean_stiffness_n_per_m": b.mean_stiffness(),
                "iso_c_gamma_n_per_m": iso_mesh_stiffness(&rig.geometry, &rig.pinion_material, &rig.gear_material),
                "analytic_te_pp_arcsec": a.te_pp_arcsec(),
                "fe_te_pp_arcsec": b.te_pp_arcsec(),
            }));
            if !args.no_plots {
                ste_plot(
                    &rig,
                    &a,
                    &b,
                    &out.join(format!("{name}-ste-analytic-vs-fe.svg")),
                )?;
            }
        }
    }
    if let Some(n) = args.convergence {
        if !(1..=6).contains(&n) {
            return Err(err(format!("--convergence {n}: expected 1..=6")));
        }
        let levels: Vec<usize> = (1..=n).collect();
        let pb = bar(
            levels.len() as u64
                * (np
                    * if spec.use_symmetry {
                        nf.div_ceil(2)
                    } else {
                        nf
                    }) as u64,
            args.quiet,
        );
        pb.set_message("convergence".to_string());
        let tick = |k: u64| pb.inc(k);
        let rows = fe::convergence(&rig, wheels[0], &spec, &levels, &tick)
            .map_err(|e| err(format!("convergence: {e}")))?;
        pb.finish_and_clear();
        let table = convergence_table(&rows);
        text.push_str(&table);
        crate::fsio::write_file(
            &out.join(format!("{name}-convergence.md")),
            table.as_bytes(),
        )?;
        summary.insert("convergence".into(), serde_json::json!(rows));
        if !args.no_plots {
            let last = rows.last().map(|r| r.q_line_pitch).unwrap_or(1.0);
            let x: Vec<f64> = rows.iter().map(|r| r.elements as f64).collect();
            let p = Panel::new(
                "C_B mesh convergence (fig. 3.3 analogue)",
                "elements",
                "compliance / finest",
            )
            .with(
                Series::line(
                    "uniform line load at the pitch point",
                    x.clone(),
                    rows.iter().map(|r| r.q_line_pitch / last).collect(),
                )
                .with_style(Style::LinePoints),
            )
            .with(
                Series::line(
                    "C_B diagonal, pitch point, mid-face",
                    x,
                    rows.iter()
                        .map(|r| {
                            r.c_diag_pitch_mid
                                / rows.last().map(|l| l.c_diag_pitch_mid).unwrap_or(1.0)
                        })
                        .collect(),
                )
                .with_style(Style::LinePoints),
            );
            crate::plot::write_svg(
                &Figure::single(p),
                &out.join(format!("{name}-convergence.svg")),
            )?;
        }
    }
    crate::fsio::write_file(
        &out.join(format!("{name}-compliance-summary.json")),
        serde_json::to_string_pretty(&serde_json::Value::Object(summary))
            .unwrap_or_default()
            .as_bytes(),
    )?;
    crate::fsio::write_file(
        &out.join(format!("{name}-compliance-summary.txt")),
        text.as_bytes(),
    )?;
    set.commit()?;
    print!("{text}");
    for (w, p) in &files {
        println!("{}: {}", w.as_str(), set_shown(&final_out, p));
    }
    Ok(Outcome::Success)
}

/// `p` (a file of the committed set) under the final folder.
fn set_shown(final_out: &Path, p: &Path) -> String {
    p.file_name()
        .map_or_else(|| p.to_path_buf(), |n| final_out.join(n))
        .display()
        .to_string()
}

/// Markdown table of a convergence study.
pub fn convergence_table(rows: &[fe::ConvergenceRow]) -> String {
    let mut t = String::new();
    let last = rows.last();
    let _ = writeln!(
        t,
        "| refine | elements | dofs | C_B(pitch, mid) [m/N] | change vs finest | q_line(pitch) [m^2/N] | change vs finest | time [s] |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
    for r in rows {
        let (d0, q0) = last
            .map(|l| (l.c_diag_pitch_mid, l.q_line_pitch))
            .unwrap_or((1.0, 1.0));
        let _ = writeln!(
            t,
            "| {} | {} | {} | {:.5e} | {:+.2} % | {:.5e} | {:+.2} % | {:.2} |",
            r.refine,
            r.elements,
            r.dofs,
            r.c_diag_pitch_mid,
            100.0 * (r.c_diag_pitch_mid / d0 - 1.0),
            r.q_line_pitch,
            100.0 * (r.q_line_pitch / q0 - 1.0),
            r.seconds
        );
    }
    t
}

/// Static TE with the analytic model of the rig and with the FE files. Returns both results
/// and a summary line.
pub fn ste_compare(
    rig: &Rig,
    pinion_file: &Path,
    gear_file: &Path,
    torque: f64,
) -> Result<(crate::gear::SteResult, crate::gear::SteResult, String), String> {
    let eval = EvalOptions::default();
    let eff = rig.all_effects();
    let ma = SteModel::new(rig, &SteOptions::default()).map_err(|e| e.to_string())?;
    let a = ma
        .evaluate(torque, &eff, &eval)
        .map_err(|e| e.to_string())?;
    let rf = fe::rig_with_files(rig, pinion_file, gear_file)?;
    let mb = SteModel::new(&rf, &SteOptions::default()).map_err(|e| e.to_string())?;
    let b = mb
        .evaluate(torque, &eff, &eval)
        .map_err(|e| e.to_string())?;
    let iso = iso_mesh_stiffness(&rig.geometry, &rig.pinion_material, &rig.gear_material);
    let line = format!(
        "static TE at {torque} N m: mean mesh stiffness analytic ({:?}) {:.4e} N/m, FE files {:.4e} N/m, ISO c_gamma {:.4e} N/m (FE {:+.1} %); TE p-p analytic {:.3} arcsec, FE {:.3} arcsec\n",
        rig.file.compliance.model,
        a.mean_stiffness(),
        b.mean_stiffness(),
        iso,
        100.0 * (b.mean_stiffness() / iso - 1.0),
        a.te_pp_arcsec(),
        b.te_pp_arcsec()
    );
    // ISO's E-scaled c' holds between elastically similar states; say where this state sits
    // for a steel pair at ISO's E_st (same w / E*) and, through its Hertz pressure at the
    // pitch point, whether that is still a steel working state: past ISO 6336-5's highest
    // sigma_Hlim the Hertz part keeps stiffening beyond what the constant c' describes
    // (docs/COMPLIANCE.md, "The mirror").
    let g = &rig.geometry;
    let steel = crate::gear::rig::Material {
        youngs_modulus_pa: iso6336::E_STEEL_PA,
        poisson_ratio: 0.3,
        density_kg_per_m3: None,
    };
    let hertz = HertzCtx {
        rho_self_m: g.curvature_radius_at(Wheel::Pinion, g.s_pitch_m),
        rho_mate_m: g.curvature_radius_at(Wheel::Gear, g.s_pitch_m),
        e_star_pa: e_star(&steel, &steel),
    };
    let w_steel = fe::design_line_load(g, torque)
        * (hertz.e_star_pa / e_star(&rig.pinion_material, &rig.gear_material));
    let p0_steel = 2.0 * w_steel / (std::f64::consts::PI * hertz.half_width(w_steel));
    let mut line = line;
    let _ = writeln!(
        line,
        "  elastically, this is a steel pair at {:.0} N/mm along the line of action (Hertz {:.0} MPa at the pitch point){}",
        w_steel * 1e-3,
        p0_steel * 1e-6,
        if p0_steel > iso6336::SIGMA_HLIM_MAX_PA {
            ": past steel's working range (ISO 6336-5 sigma_Hlim <= 1650 MPa), where ISO's constant \
             c' misses the Hertz stiffening; compare at the elastically similar load (docs/COMPLIANCE.md)"
        } else {
            ""
        }
    );
    Ok((a, b, line))
}

fn ste_plot(
    rig: &Rig,
    a: &crate::gear::SteResult,
    b: &crate::gear::SteResult,
    path: &Path,
) -> Result<(), CliError> {
    // One mesh cycle plus a bit, as roll angle of the pinion [deg].
    let n = (a.positions_per_mesh * 2).min(a.theta_rad.len());
    let x: Vec<f64> = a.theta_rad[..n].iter().map(|t| t.to_degrees()).collect();
    let title = format!(
        "{}: analytic (\"simplified\") vs FE compliance (\"modified\") at {} N m (fig. 6.15 analogue)",
        rig.file.name,
        rig.torque_nm()
    );
    let p1 = Panel::new(title, "pinion roll angle [deg]", "TE [arcsec]")
        .with(Series::line(
            "analytic compliance",
            x.clone(),
            a.te_arcsec[..n].to_vec(),
        ))
        .with(Series::line(
            "FE compliance (tooth-compliance/1)",
            x.clone(),
            b.te_arcsec[..n].to_vec(),
        ));
    let p2 = Panel::new("mesh stiffness", "pinion roll angle [deg]", "k [N/um]")
        .with(Series::line(
            "analytic compliance",
            x.clone(),
            a.k_tangent_n_per_m[..n].iter().map(|k| k * 1e-6).collect(),
        ))
        .with(Series::line(
            "FE compliance",
            x,
            b.k_tangent_n_per_m[..n].iter().map(|k| k * 1e-6).collect(),
        ));
    crate::plot::write_svg(&Figure::new(vec![p1, p2]), path)?;
    Ok(())
}

fn contact_plot(rig: &Rig, run: &WheelRun, path: &Path) -> Result<(), CliError> {
    let g = &rig.geometry;
    let c = &run.contact;
    let m = match run.wheel {
        Wheel::Pinion => &rig.pinion_material,
        Wheel::Gear => &rig.gear_material,
    };
    let w = c.line_load_n_per_m;
    let (mut we, mut jo, mut pa) = (Vec::new(), Vec::new(), Vec::new());
    for (k, &r) in c.radii_m.iter().enumerate() {
        let s = g.s_at_radius(run.wheel, r);
        let other = match run.wheel {
            Wheel::Pinion => Wheel::Gear,
            Wheel::Gear => Wheel::Pinion,
        };
        let hz = HertzCtx {
            rho_self_m: g.curvature_radius_at(run.wheel, s),
            rho_mate_m: g.curvature_radius_at(other, s),
            e_star_pa: crate::gear::compliance::e_star(&rig.pinion_material, &rig.gear_material),
        };
        let refs = fe::hertz_refs(
            m,
            w,
            hz.half_width(w),
            hz.rho_self_m,
            c.h_centre_m[k],
            g.face_width_m,
        );
        we.push(refs.weber * w * 1e6);
        jo.push(refs.johnson * w * 1e6);
        pa.push(refs.palmgren * w * 1e6);
    }
    let x = c.roll_angle_deg.clone();
    let p = Panel::new(
        format!(
            "local contact deformation of one tooth at {:.1} N/mm (fig. 3.11 analogue)",
            w * 1e-3
        ),
        "roll angle [deg]",
        "approach [um]",
    )
    .with(
        Series::line(
            "FE 2D tooth pair, gap contact (A to mid-plane B)",
            x.clone(),
            c.compliance_m2_per_n.iter().map(|v| v * w * 1e6).collect(),
        )
        .with_style(Style::LinePoints),
    )
    .with(Series::line(
        "FE 2D, Hertz pressure load (previous)",
        run.contact_hertz.roll_angle_deg.clone(),
        run.contact_hertz
            .compliance_m2_per_n
            .iter()
            .map(|v| v * w * 1e6)
            .collect(),
    ))
    .with(Series::line("Weber (to centre line)", x.clone(), we))
    .with(Series::line(
        "Johnson (to centre of curvature)",
        x.clone(),
        jo,
    ))
    .with(Series::line("Palmgren (empirical, half)", x, pa));
    crate::plot::write_svg(&Figure::single(p), path)?;
    Ok(())
}

/// Per contact position: roll [deg], a [mm], h [mm], approach FE (gap), Weber, Johnson, Palmgren
/// [um] at the design load, local/body [%] (body: uniform line load at the nearest profile
/// point), FE contact half-width from the gap forces [mm], FE with the Hertz pressure load
/// [um].
pub fn contact_rows(rig: &Rig, run: &WheelRun) -> Vec<[f64; 10]> {
    let g = &rig.geometry;
    let c = &run.contact;
    let m = match run.wheel {
        Wheel::Pinion => &rig.pinion_material,
        Wheel::Gear => &rig.gear_material,
    };
    let other = match run.wheel {
        Wheel::Pinion => Wheel::Gear,
        Wheel::Gear => Wheel::Pinion,
    };
    let w = c.line_load_n_per_m;
    let nf = run.body.deck.n_face;
    c.radii_m
        .iter()
        .enumerate()
        .map(|(k, &r)| {
            let s = g.s_at_radius(run.wheel, r);
            let hz = HertzCtx {
                rho_self_m: g.curvature_radius_at(run.wheel, s),
                rho_mate_m: g.curvature_radius_at(other, s),
                e_star_pa: crate::gear::compliance::e_star(
                    &rig.pinion_material,
                    &rig.gear_material,
                ),
            };
            let refs = fe::hertz_refs(
                m,
                w,
                c.half_width_m[k],
                hz.rho_self_m,
                c.h_centre_m[k],
                g.face_width_m,
            );
            let a = (0..run.body.deck.n_profile)
                .min_by(|&x, &y| {
                    (run.body.deck.points[x * nf].radius_m - r)
                        .abs()
                        .total_cmp(&(run.body.deck.points[y * nf].radius_m - r).abs())
                })
                .unwrap_or(0);
            let q = run.body.line_load_compliance(a);
            [
                c.roll_angle_deg[k],
                c.half_width_m[k] * 1e3,
                c.h_centre_m[k] * 1e3,
                c.compliance_m2_per_n[k] * w * 1e6,
                refs.weber * w * 1e6,
                refs.johnson * w * 1e6,
                refs.palmgren * w * 1e6,
                100.0 * c.compliance_m2_per_n[k] / q,
                c.fe_half_width_m.get(k).copied().unwrap_or(f64::NAN) * 1e3,
                run.contact_hertz
                    .compliance_m2_per_n
                    .get(k)
                    .copied()
                    .unwrap_or(f64::NAN)
                    * w
                    * 1e6,
            ]
        })
        .collect()
}
