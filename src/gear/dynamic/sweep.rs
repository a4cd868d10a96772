//! Speed sweeps: independent operating points in parallel (rayon), and the tooth-mesh
//! harmonic amplitudes vs speed with the resonance they show.

use super::effects::DynEffects;
use super::simulate::{Conditions, RunResult, SimError, Simulator};
use crate::limits;
use rayon::prelude::*;

/// One row of a sweep summary.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRow {
    pub speed_hz: f64,
    pub pinion_teeth: u32,
    /// Tooth-mesh harmonics 1..=3 of the dynamic TE [arcsec].
    pub mesh_harmonics_arcsec: [f64; 3],
    /// Ratio of the first mesh harmonic to the static TE's.
    pub mesh_harmonic_ratio: f64,
    pub te_peak_to_peak_arcsec: f64,
    pub dynamic_factor: f64,
    pub contact_lost_fraction: f64,
    pub last_change: f64,
}

impl SweepRow {
    pub fn of(r: &RunResult) -> SweepRow {
        let h: Vec<f64> = (1..=3).map(|k| r.mesh_harmonic(k).amplitude).collect();
        let te = r.te_arcsec();
        let (lo, hi) = te
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
        let s1 = r.static_mesh_harmonic(1).amplitude;
        SweepRow {
            speed_hz: r.speed_hz,
            pinion_teeth: r.pinion_teeth,
            mesh_harmonics_arcsec: [h[0], h[1], h[2]],
            mesh_harmonic_ratio: h[0] / s1.max(1e-300),
            te_peak_to_peak_arcsec: hi - lo,
            dynamic_factor: r.dynamic_factor(),
            contact_lost_fraction: r.info.contact_lost_fraction,
            last_change: r.info.last_change,
        }
    }
}

/// Parse `a:b:step` (inclusive of b within half a step) or a comma list into speeds [Hz].
pub fn parse_speeds(s: &str) -> Result<Vec<f64>, String> {
    let bad = |m: &str| format!("--speeds {s}: {m}");
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("expected a number, found \"{t}\"")))
    };
    let v: Vec<f64> = if s.contains(':') {
        let parts: Vec<&str> = s.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("expected start:stop:step"));
        }
        let (a, b, st) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
        if st <= 0.0 || b < a {
            return Err(bad("need step > 0 and stop >= start"));
        }
        // Counted in f64 first: (b - a) / st may be far beyond usize.
        let n = ((b - a) / st + 0.5).floor();
        if n.is_nan() || n >= limits::MAX_SPEEDS as f64 {
            return Err(bad(&format!(
                "{} speeds exceed the limit {} (docs/LIMITS.md)",
                n + 1.0,
                limits::MAX_SPEEDS
            )));
        }
        (0..=n as usize).map(|i| a + i as f64 * st).collect()
    } else {
        s.split(',').map(num).collect::<Result<_, _>>()?
    };
    if v.len() > limits::MAX_SPEEDS {
        return Err(bad(&format!(
            "{} speeds exceed the limit {} (docs/LIMITS.md)",
            v.len(),
            limits::MAX_SPEEDS
        )));
    }
    for x in &v {
        limits::RUN_SPEED_HZ.check(*x).map_err(|m| bad(&m))?;
    }
    Ok(v)
}

/// Check a whole sweep before it starts: the speed count and speeds x samples per run (every
/// run is kept in memory and written) against `limits`.
pub fn check_sweep(sim: &Simulator, speeds: &[f64]) -> Result<(), String> {
    let n = sim.samples_per_run()?;
    limits::check_speed_sweep(speeds.len(), n).map_err(|m| format!("--speeds: {m}"))
}

/// Run every speed (in parallel); `on_done` is called after each point (progress bars).
pub fn sweep(
    sim: &Simulator,
    speeds: &[f64],
    pinion_torque_nm: f64,
    effects: &DynEffects,
    on_done: &(dyn Fn() + Sync),
) -> Vec<Result<RunResult, SimError>> {
    speeds
        .par_iter()
        .map(|&s| {
            let r = sim.run(&Conditions {
                speed_hz: s,
                pinion_torque_nm,
                effects: effects.clone(),
            });
            on_done();
            r
        })
        .collect()
}

/// Speed of the largest first mesh harmonic with a parabolic refinement through its
/// neighbours (in log amplitude); `None` for fewer than 3 rows.
pub fn resonance_speed(rows: &[SweepRow]) -> Option<(f64, f64)> {
    if rows.len() < 3 {
        return None;
    }
    let (i, r) = rows
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.mesh_harmonics_arcsec[0].total_cmp(&b.1.mesh_harmonics_arcsec[0]))?;
    if i == 0 || i == rows.len() - 1 {
        return Some((r.speed_hz, r.mesh_harmonics_arcsec[0]));
    }
    let (x0, x1, x2) = (rows[i - 1].speed_hz, r.speed_hz, rows[i + 1].speed_hz);
    let (y0, y1, y2) = (
        rows[i - 1].mesh_harmonics_arcsec[0].ln(),
        r.mesh_harmonics_arcsec[0].ln(),
        rows[i + 1].mesh_harmonics_arcsec[0].ln(),
    );
    let d = (x0 - x1) * (x0 - x2) * (x1 - x2);
    let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / d;
    let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / d;
    if a >= 0.0 {
        return Some((x1, r.mesh_harmonics_arcsec[0]));
    }
    let xv = (-b / (2.0 * a)).clamp(x0, x2);
    Some((xv, r.mesh_harmonics_arcsec[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_lists_parse_inclusively_and_reject_nonsense() {
        let v = parse_speeds("2:12:0.25").unwrap();
        assert_eq!(v.len(), 41);
        assert!((v[40] - 12.0).abs() < 1e-12);
        assert_eq!(parse_speeds("4,8").unwrap(), vec![4.0, 8.0]);
        assert!(parse_speeds("2:1:0.5").is_err());
        assert!(parse_speeds("2:x:0.5").is_err());
        assert!(parse_speeds("0,4").is_err());
    }
}
