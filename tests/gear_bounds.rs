//! Issue 21 ("Results that cannot lie"), gear side: the fuzzing reproducers as regression
//! tests. Every size has a bound from `limits` with an error naming the file and key (or
//! the flag), the limit and the cost; absurd reals are refused with their key; a TE beyond one
//! radian is refused at its line; declared encoder lines are checked against the edge rate.
//! Each bound is checked on both sides (at the limit accepted, one past it refused).

use gearfe::formats::encoder_edges::EncoderEdges;
use gearfe::formats::te_record::TeRecord;
use gearfe::gear::dynamic::params::DynParams;
use gearfe::gear::dynamic::simulate::{excitation_for, Conditions, Simulator, SolverSettings};
use gearfe::gear::dynamic::sweep;
use gearfe::gear::ste::{SteModel, SteOptions};
use gearfe::gear::Rig;
use gearfe::limits;
use gearfe::signal::{plan_grid, TeOptions};
use std::path::{Path, PathBuf};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn read(p: &str) -> String {
    std::fs::read_to_string(repo(p)).unwrap()
}

fn dte_text() -> String {
    read("decks/dte/thesis-steel.toml")
}

/// Line (1-based) of the first line of `text` starting with `prefix`.
fn line_of(text: &str, prefix: &str) -> usize {
    text.lines().position(|l| l.starts_with(prefix)).unwrap() + 1
}

fn simulator(p: &DynParams) -> Simulator {
    Simulator::new(
        p.clone(),
        excitation_for(p).unwrap(),
        SolverSettings::default(),
    )
}

// ---- the panic (krylov.rs:57) ------------------------------------------------------------

/// `gearfe dte decks/dte/thesis-steel.toml --speeds=1e308:1e308:1` panicked in GMRES: the
/// speed is refused by the flag's parser, and the library call returns an error.
#[test]
fn speed_1e308_is_refused_not_a_panic() {
    let e = sweep::parse_speeds("1e308:1e308:1").unwrap_err();
    assert!(
        e.starts_with("--speeds 1e308:1e308:1: 1e308 Hz is outside the accepted range"),
        "{e}"
    );
    assert!(sweep::parse_speeds("1e4").is_ok());
    assert!(sweep::parse_speeds("1.0001e4").is_err());
    let p = DynParams::parse(Path::new("thesis-steel.toml"), &dte_text()).unwrap();
    let sim = simulator(&p);
    for s in [1e308, f64::INFINITY, 1e-300] {
        let r = sim.run(&Conditions {
            speed_hz: s,
            pinion_torque_nm: 40.0,
            effects: Default::default(),
        });
        let m = r.unwrap_err().to_string();
        assert!(m.starts_with("speed: "), "{m}");
    }
}

/// The same through the command line (argument-level): an error, exit 2, no panic.
#[test]
fn cli_dte_speed_1e308_is_an_error() {
    use clap::Parser;
    let out = std::env::temp_dir().join(format!("gearfe-bounds-dte-{}", std::process::id()));
    let deck = repo("decks/dte/thesis-steel.toml");
    let cli = gearfe::cli::Cli::try_parse_from([
        "gearfe",
        "dte",
        deck.to_str().unwrap(),
        "--speeds=1e308:1e308:1",
        "--out",
        out.to_str().unwrap(),
    ])
    .unwrap();
    let e = gearfe::cli::dispatch(&cli).unwrap_err();
    assert!(
        e.message.contains("--speeds 1e308:1e308:1"),
        "{}",
        e.message
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// `pinion_base_radius_m = 1e-200` panicked the same way: refused with file:line and key.
#[test]
fn base_radius_1e_200_is_refused_with_its_key() {
    let text = dte_text().replacen(
        "pinion_base_radius_m = 0.0463",
        "pinion_base_radius_m = 1e-200",
        1,
    );
    let e = DynParams::parse(Path::new("d.toml"), &text).unwrap_err();
    let want = format!(
        "d.toml:{}:1: gears.pinion_base_radius_m: 1e-200 m is outside the accepted range [1e-4, 1e1] m",
        line_of(&text, "pinion_base_radius_m")
    );
    assert_eq!(e.to_string(), want);
    // Every mass, stiffness and torque is range checked the same way.
    for (key, bad) in [
        ("bearing_mass_kg = 0.127", "bearing_mass_kg = 1e300"),
        (
            "mesh_stiffness_n_per_m = 3.0e8",
            "mesh_stiffness_n_per_m = 1e-30",
        ),
        ("pinion_torque_nm = 40.0", "pinion_torque_nm = 1e12"),
    ] {
        let t = dte_text().replacen(key, bad, 1);
        let k = key.split(' ').next().unwrap();
        let e = DynParams::parse(Path::new("d.toml"), &t).unwrap_err();
        assert!(e.message.contains(&format!(".{k}: ")), "{e}");
        assert_eq!(e.line, line_of(&t, k), "{e}");
    }
}

// ---- sizes ---------------------------------------------------------------------------------

/// `samples_per_mesh = 100000000` asked for 25.6 GB: refused with the key and the range; a
/// grid inside the per-mesh range but too long over the basic period (31:32 teeth, lcm 992)
/// is refused with the limit and the cost.
#[test]
fn samples_per_mesh_is_bounded_by_key_and_by_basic_period() {
    let text = dte_text().replacen("samples_per_mesh = 64", "samples_per_mesh = 100000000", 1);
    let e = DynParams::parse(Path::new("d.toml"), &text).unwrap_err();
    assert_eq!(e.line, line_of(&text, "samples_per_mesh"));
    assert!(
        e.message
            .starts_with("excitation.samples_per_mesh: expected 8..=4096, found 100000000"),
        "{e}"
    );
    // 1024 x lcm(31, 32) = 1,015,808 <= 2^20 is accepted; 1057 x 992 = 1,048,544 too; 1058 x
    // 992 = 1,049,536 is one mesh past the limit.
    let teeth = |t: &str| t.replacen("pinion_teeth = 32", "pinion_teeth = 31", 1);
    for (spm, ok) in [(1024, true), (1057, true), (1058, false)] {
        let t = teeth(&dte_text()).replacen(
            "samples_per_mesh = 64",
            &format!("samples_per_mesh = {spm}"),
            1,
        );
        let r = DynParams::parse(Path::new("d.toml"), &t);
        assert_eq!(r.is_ok(), ok, "{spm}: {r:?}");
        if let Err(e) = r {
            assert!(
                e.message
                    .starts_with("excitation.samples_per_mesh: 1058 with 31:32 teeth:")
                    && e.message.contains("= 1049536 exceeds the limit 1048576")
                    && e.message.contains("MB"),
                "{e}"
            );
        }
    }
}

/// `pinion_teeth = 100000` ran 61 s and wrote 2.4 GB: refused in DTE and rig files.
#[test]
fn teeth_are_bounded_in_dte_and_rig_files() {
    let text = dte_text().replacen("pinion_teeth = 32", "pinion_teeth = 100000", 1);
    let e = DynParams::parse(Path::new("d.toml"), &text).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "d.toml:{}:1: gears.pinion_teeth: 100000: expected 3..=1000 teeth",
            line_of(&text, "pinion_teeth")
        )
    );
    let rig = read("decks/rigs/thesis-steel-32-49.toml");
    let big = rig.replacen("[pinion]\nteeth = 32", "[pinion]\nteeth = 100000", 1);
    let e = Rig::from_toml_str(&big, Path::new("r.toml")).unwrap_err();
    assert!(
        e.message
            .starts_with("pinion.teeth: 100000 teeth: expected 5..=1000"),
        "{e}"
    );
    // Teeth inside the bound whose basic period is too long: 997:1000, lcm 997,000.
    let long = rig
        .replacen("[pinion]\nteeth = 32", "[pinion]\nteeth = 997", 1)
        .replacen("[gear]\nteeth = 49", "[gear]\nteeth = 1000", 1);
    let e = Rig::from_toml_str(&long, Path::new("r.toml")).unwrap_err();
    assert_eq!(e.line, line_of(&long, "positions_per_mesh"), "{e}");
    assert!(
        e.message
            .starts_with("solver.positions_per_mesh: 256 with 997:1000 teeth:")
            && e.message
                .contains(&format!("= {} exceeds", 256u64 * 997_000)),
        "{e}"
    );
}

/// Static solver: the positions of one solve (positions per mesh x lcm) and of a torque sweep.
#[test]
fn static_positions_and_torque_sweep_are_bounded() {
    let rig = Rig::load(&repo("decks/rigs/thesis-steel-32-32.toml")).unwrap();
    let opts = |npm| SteOptions {
        positions_per_mesh: Some(npm),
        ..Default::default()
    };
    // 32:32: lcm 32; 8192 x 32 = 262,144 fits; on 32:49 (lcm 1568) 1024 x 1568 = 1,605,632
    // does not.
    let m = SteModel::new(&rig, &opts(256)).unwrap();
    assert_eq!(m.positions_per_basic_period(), 256 * 32);
    let per_run = 256 * 32;
    let most = limits::MAX_TORQUE_SWEEP_POSITIONS / per_run;
    assert!(m.check_torque_sweep(most).is_ok());
    let e = m.check_torque_sweep(most + 1).unwrap_err();
    assert!(
        e.starts_with(&format!(
            "torques x positions per run ({} x {per_run})",
            most + 1
        )),
        "{e}"
    );
    assert!(m.check_torque_sweep(limits::MAX_TORQUES + 1).is_err());
    let r49 = Rig::load(&repo("decks/rigs/thesis-steel-32-49.toml")).unwrap();
    let e = match SteModel::new(&r49, &opts(1024)) {
        Ok(_) => panic!("1024 positions per mesh on 32:49 accepted"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("= 1605632 exceeds the limit 1048576"), "{e}");
}

/// A speed sweep holds and writes every run: speeds x samples per run is bounded
/// (thesis steel: 64 x 32 = 2048 samples per run, so 4096 speeds fill 2^23 exactly).
#[test]
fn speed_sweep_total_is_bounded() {
    let p = DynParams::parse(Path::new("thesis-steel.toml"), &dte_text()).unwrap();
    let sim = simulator(&p);
    assert_eq!(sim.samples_per_run().unwrap(), 2048);
    assert!(sweep::check_sweep(&sim, &vec![4.0; 4096]).is_ok());
    let e = sweep::check_sweep(&sim, &vec![4.0; 4097]).unwrap_err();
    assert!(
        e.starts_with("--speeds: speeds x samples per run (4097 x 2048) = 8390656 exceeds"),
        "{e}"
    );
    let e = sweep::parse_speeds("1:1000:0.01").unwrap_err();
    assert!(e.contains("99901 speeds exceed the limit 10000"), "{e}");
    // The output grid override is bounded like the file key.
    let mut s = sim.clone();
    s.settings.samples_per_mesh = Some(100_000);
    assert!(s
        .samples_per_run()
        .unwrap_err()
        .contains("--samples-per-mesh"));
}

// ---- te-record -----------------------------------------------------------------------------

/// A te-record with TE = 1e300 reported "RMS inf", exit 0: refused at its line and column.
#[test]
fn te_record_1e300_is_refused_with_file_line() {
    let text = read("tests/data/te-cases/v5-steel-static-40nm.csv");
    let first = line_of(&text, "pinion_angle_rad") + 1;
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let row = &mut lines[first - 1];
    let angle = row.split(',').next().unwrap().to_string();
    *row = format!("{angle},1e300");
    let bad = lines.join("\n");
    let e = TeRecord::parse(Path::new("v5.csv"), &bad).unwrap_err();
    assert_eq!((e.line, e.column), (first, Some(angle.len() + 2)), "{e}");
    assert!(e.to_string().starts_with(&format!(
        "v5.csv:{first}:{}: te_arcsec: 1e300 arcsec is beyond any transmission error",
        angle.len() + 2
    )));
    // A record built in memory cannot bypass the bound: the spectra refuse it.
    let (mut rec, _) = TeRecord::parse(Path::new("v5.csv"), &text).unwrap();
    rec.te_arcsec[3] = 1e300;
    let e = gearfe::signal::spectra::order_spectrum(&rec, gearfe::signal::Shaft::Pinion)
        .unwrap_err()
        .to_string();
    assert!(e.contains("TE sample 3 is 1e300 arcsec"), "{e}");
}

// ---- encoder edges -------------------------------------------------------------------------

fn v6_with_lines(lines: &str) -> String {
    read("tests/data/te-cases/v6-steel-8hz-30nm-edges-I-II.csv").replacen(
        "# lines_per_rev = 3600",
        &format!("# lines_per_rev = {lines}"),
        1,
    )
}

/// `lines_per_rev = 1` on the 3,600-line v6 file ran 48 s and wrote 1.4 GB, 36 was accepted
/// silently: both are refused naming the key, the declared value and the 3600 the edge rate
/// implies (28,080 edges in 0.975 s at 8 Hz).
#[test]
fn declared_lines_1_and_36_on_a_3600_line_file_are_refused() {
    let text = v6_with_lines("3600");
    let key_line = line_of(&text, "# lines_per_rev");
    assert!(EncoderEdges::parse(Path::new("v6.csv"), &text).is_ok());
    for declared in ["1", "36", "3564", "3637"] {
        let e = EncoderEdges::parse(Path::new("v6.csv"), &v6_with_lines(declared)).unwrap_err();
        assert_eq!(e.line, key_line, "{e}");
        assert!(
            e.message.starts_with(&format!(
                "metadata `lines_per_rev` = {declared} disagrees with the data: the input shaft's"
            )) && e.message.contains("imply 3600.0 lines per revolution"),
            "{e}"
        );
    }
    // Within 1 %: 3565 (-0.97 %) and 3636 (+1.0 %) are accepted.
    for declared in ["3565", "3636"] {
        assert!(EncoderEdges::parse(Path::new("v6.csv"), &v6_with_lines(declared)).is_ok());
    }
    let e = EncoderEdges::parse(Path::new("v6.csv"), &v6_with_lines("2000000")).unwrap_err();
    assert!(
        e.message.contains("2000000 lines exceed the limit 1048576"),
        "{e}"
    );
}

/// The TE grid is bounded (samples per revolution and the whole grid).
#[test]
fn te_grid_is_bounded() {
    let e = EncoderEdges::parse(Path::new("v6.csv"), &v6_with_lines("3600")).unwrap();
    let opts = |s| TeOptions {
        samples_per_rev: s,
        ..Default::default()
    };
    assert!(plan_grid(&[&e], &opts(limits::MAX_SAMPLES_PER_REV)).is_ok());
    let m = plan_grid(&[&e], &opts(limits::MAX_SAMPLES_PER_REV + 1))
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("--samples-per-rev") && m.contains("65537"),
        "{m}"
    );
}

/// docs/LIMITS.md lists every constant of `limits` (the reference the errors point at).
#[test]
fn limits_doc_lists_every_constant() {
    let src = read("src/limits.rs");
    let doc = read("docs/LIMITS.md");
    let names: Vec<&str> = src
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub const "))
        .filter_map(|l| l.split(':').next())
        .collect();
    assert!(names.len() > 30, "{names:?}");
    let missing: Vec<_> = names
        .iter()
        .filter(|n| !doc.contains(&format!("`{n}`")))
        .collect();
    assert!(
        missing.is_empty(),
        "missing from docs/LIMITS.md: {missing:?}"
    );
    // The values stated for the sizes are the constants' values.
    for (name, v) in [
        ("MAX_TEETH", limits::MAX_TEETH as usize),
        ("MAX_SAMPLES_PER_MESH", limits::MAX_SAMPLES_PER_MESH),
        ("MAX_POSITIONS_PER_MESH", limits::MAX_POSITIONS_PER_MESH),
        ("MAX_FACE_SLICES", limits::MAX_FACE_SLICES),
    ] {
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| `{name}` |")));
        assert_eq!(
            row.and_then(|r| r.split('|').nth(2)).map(str::trim),
            Some(v.to_string().as_str()),
            "{name}"
        );
    }
}

/// A counter that misses a pulse (edges renumbered, as a real recorder writes them) shifted
/// every later angle by a line pitch: the v6 record with one input edge in 997 dropped gave
/// TE RMS 104 arcsec instead of 3.3, silently. Missing and doubled pulses are refused at their
/// line with the interval ratio.
#[test]
fn missing_and_doubled_pulses_are_refused_at_their_line() {
    let text = read("tests/data/te-cases/v6-steel-8hz-30nm-edges-I-II.csv");
    let head = line_of(&text, "shaft,edge,time_s");
    let rows: Vec<&str> = text.lines().collect();
    // Drop the input row of edge 500 and renumber the later input edges.
    let drop = head
        + rows[head..]
            .iter()
            .position(|l| l.starts_with("input,500,"))
            .unwrap();
    let mut out = Vec::new();
    let mut shift = false;
    for (i, l) in rows.iter().enumerate() {
        if i == drop {
            shift = true;
            continue;
        }
        match l.split(',').collect::<Vec<_>>()[..] {
            ["input", e, t] if shift => {
                out.push(format!("input,{},{t}", e.parse::<usize>().unwrap() - 1))
            }
            _ => out.push(l.to_string()),
        }
    }
    let missing = out.join("\n") + "\n";
    let e = EncoderEdges::parse(Path::new("m.csv"), &missing).unwrap_err();
    // The first input row after the dropped one (now numbered 500).
    assert_eq!(e.line, line_of(&missing, "input,500,"), "{e}");
    assert!(e.message.contains("input edge 500 comes"), "{e}");
    assert!(e.message.contains("2.00x the interval before it"), "{e}");
    assert!(e.message.contains("about 1 pulse(s) missing"), "{e}");
    // A doubled trigger: an extra edge 1 us after input edge 500.
    let mut doubled = Vec::new();
    for l in text.lines() {
        if let ["input", e, t] = l.split(',').collect::<Vec<_>>()[..] {
            let e: usize = e.parse().unwrap();
            let t: f64 = t.parse().unwrap();
            if e > 500 {
                doubled.push(format!("input,{},{t:.10}", e + 1));
                continue;
            }
            doubled.push(l.to_string());
            if e == 500 {
                doubled.push(format!("input,501,{:.10}", t + 1e-6));
            }
            continue;
        }
        doubled.push(l.to_string());
    }
    let e = EncoderEdges::parse(Path::new("d.csv"), &(doubled.join("\n") + "\n")).unwrap_err();
    assert!(
        e.message.contains("input edge 501 comes 1.0000e-6 s"),
        "{e}"
    );
    assert!(e.message.contains("an extra (doubled) pulse"), "{e}");
    // The record itself passes.
    assert!(EncoderEdges::parse(Path::new("v6.csv"), &text).is_ok());
}
