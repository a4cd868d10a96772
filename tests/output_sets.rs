//! Output sets are complete or absent (issue 21): a run killed at any point leaves either the
//! complete new set or the earlier set untouched (plus at most a staging folder as the marker),
//! never a mix; a bad `--out` is refused before any work.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

const BIN: &str = env!("CARGO_BIN_EXE_gearfe");

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gearfe-outsets-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file below `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, rel: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(root.join(rel)).unwrap() {
            let e = e.unwrap();
            let r = rel.join(e.file_name());
            if e.file_type().unwrap().is_dir() {
                walk(root, &r, out);
            } else {
                out.insert(
                    r.to_string_lossy().to_string(),
                    std::fs::read(root.join(&r)).unwrap(),
                );
            }
        }
    }
    let mut m = BTreeMap::new();
    if dir.exists() {
        walk(dir, Path::new(""), &mut m);
    }
    m
}

/// The manifest's file list equals what is in the folder, and every JSON parses.
fn is_complete_set(files: &BTreeMap<String, Vec<u8>>) -> bool {
    let Some(m) = files.get("manifest.json") else {
        return false;
    };
    let v: serde_json::Value = serde_json::from_slice(m).unwrap();
    let listed: Vec<String> = v["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    let present: Vec<String> = files
        .keys()
        .filter(|k| *k != "manifest.json")
        .cloned()
        .collect();
    v["completed"] == true
        && listed == present
        && files
            .iter()
            .filter(|(k, _)| k.ends_with(".json"))
            .all(|(_, b)| serde_json::from_slice::<serde_json::Value>(b).is_ok())
}

/// Staging folders beside the output folder `out` (all of them in `parent` with `out = None`).
fn staging_left(parent: &Path, out: Option<&str>) -> usize {
    let prefix = format!(".{}.gearfe-staging-", out.unwrap_or(""));
    std::fs::read_dir(parent)
        .unwrap()
        .filter(|e| {
            let n = e
                .as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .to_string();
            match out {
                Some(_) => n.starts_with(&prefix),
                None => n.contains(".gearfe-staging-"),
            }
        })
        .count()
}

fn run_cmd(deck: &Path, out: &Path) -> Command {
    let mut c = Command::new(BIN);
    c.args([
        "run",
        deck.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .args(["--format", "all", "-q"])
    .stdout(Stdio::null())
    .stderr(Stdio::null());
    c
}

/// A SOL 103 cube whose run takes long enough to be killed part way (modes, CSV and VTK).
fn cube(dir: &Path) -> PathBuf {
    let p = dir.join("cube.bdf");
    std::fs::write(&p, gearfe::cli::bench::cube_deck(8, 20, "full").unwrap()).unwrap();
    p
}

#[test]
fn killed_runs_leave_the_old_set_or_the_complete_new_one() {
    let dir = scratch("kill");
    let deck = cube(&dir);
    // The reference duration for the kill points: the faster of a fresh run and a rerun.
    let mut full = std::time::Duration::MAX;
    for _ in 0..2 {
        let t0 = Instant::now();
        assert!(run_cmd(&deck, &dir.join("ref")).status().unwrap().success());
        full = full.min(t0.elapsed());
        assert!(is_complete_set(&snapshot(&dir.join("ref"))));
    }
    let mut outcomes = BTreeMap::new();
    let mut killed = Vec::new();
    for (k, frac) in [0.2, 0.5, 0.99].into_iter().enumerate() {
        for over_earlier in [false, true] {
            for sig in ["KILL", "TERM"] {
                let out = dir.join(format!("o{k}{over_earlier}{sig}"));
                killed.push(out.clone());
                if over_earlier {
                    assert!(run_cmd(&deck, &out).status().unwrap().success());
                }
                let before = snapshot(&out);
                let mut child = run_cmd(&deck, &out).spawn().unwrap();
                std::thread::sleep(full.mul_f64(frac));
                let _ = Command::new("kill")
                    .args([format!("-{sig}"), child.id().to_string()])
                    .status();
                let _ = child.wait();
                let after = snapshot(&out);
                let outcome = if after.is_empty() && !out.exists() {
                    "absent"
                } else if after == before {
                    "old set untouched"
                } else if is_complete_set(&after) {
                    "complete new set"
                } else {
                    panic!(
                        "kill -{sig} at {:.0} % left a mixed set in {}: {:?}",
                        frac * 100.0,
                        out.display(),
                        after.keys().collect::<Vec<_>>()
                    )
                };
                if over_earlier {
                    assert_ne!(outcome, "absent", "the earlier set vanished");
                }
                if sig == "TERM" {
                    let name = out.file_name().unwrap().to_string_lossy().to_string();
                    assert_eq!(
                        staging_left(&dir, Some(&name)),
                        0,
                        "SIGTERM must remove the staging folder"
                    );
                }
                *outcomes.entry(outcome).or_insert(0) += 1;
            }
        }
    }
    // A SIGKILL cannot clean up: its staging folder is the marker, removed by the next run.
    // One rerun per killed name whose staging folder is still there.
    for out in &killed {
        let name = out.file_name().unwrap().to_string_lossy().to_string();
        if staging_left(&dir, Some(&name)) > 0 {
            assert!(run_cmd(&deck, out).status().unwrap().success());
            assert!(is_complete_set(&snapshot(out)));
        }
    }
    assert_eq!(
        staging_left(&dir, None),
        0,
        "stale staging folders not removed"
    );
    eprintln!("kill outcomes over 12 runs: {outcomes:?} (full run {full:?})");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_rerun_with_fewer_formats_leaves_no_stale_files() {
    let dir = scratch("stale");
    let deck = cube(&dir);
    let out = dir.join("res");
    assert!(run_cmd(&deck, &out).status().unwrap().success());
    let n_all = snapshot(&out).len();
    let st = Command::new(BIN)
        .args([
            "run",
            deck.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--format", "json", "-q"])
        .status()
        .unwrap();
    assert!(st.success());
    let files: Vec<String> = snapshot(&out).into_keys().collect();
    assert_eq!(
        files,
        vec!["cube.json", "manifest.json"],
        "from {n_all} files"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_out_is_refused_before_any_work() {
    let dir = scratch("bad");
    let deck = cube(&dir);
    // A folder holding files no gearfe run wrote is never replaced.
    let foreign = dir.join("mine");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "keep me").unwrap();
    let o = Command::new(BIN)
        .args(["run", deck.to_str().unwrap(), "--out"])
        .arg(&foreign)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("notes.txt") && err.contains("--out"), "{err}");
    assert_eq!(
        std::fs::read_to_string(foreign.join("notes.txt")).unwrap(),
        "keep me"
    );
    // An output folder under a regular file cannot be created: refused at once (a 10^3 cube
    // takes far longer than the refusal, but no timing is asserted: nothing may be written).
    let o = Command::new(BIN)
        .args(["run", deck.to_str().unwrap(), "--out"])
        .arg(deck.join("x"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot use --out"));
    assert_eq!(staging_left(&dir, None), 0);
    let _ = std::fs::remove_dir_all(&dir);
}
