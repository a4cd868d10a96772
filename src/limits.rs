//! Every bound on a gear-side size and every accepted physical range, in one place (a
//! foundation module: the readers in `formats` use it as much as `gear` and `signal`).
//!
//! Sizes are bounded by what a request costs: the number of samples a run holds and writes
//! times the measured bytes and seconds per sample (debug build, 2 shared cores; a release
//! build runs about 10x faster at the same memory). Ranges of physical reals are wide enough
//! for any real gear pair and narrow enough to refuse what is not one (a 1e-200 m radius, a
//! 1e308 Hz speed), so no non-finite number can appear downstream. Listed in docs/LIMITS.md
//! (a test holds that list to the constants here); reproduce the per-sample costs with
//! `/usr/bin/time -f "%e s %M kB" gearfe dte decks/dte/thesis-steel.toml --speeds 2:6:0.5`
//! on a deck with `pinion_teeth = 3200`.

/// Teeth per wheel (rig and DTE files).
pub const MAX_TEETH: u32 = 1000;
/// Samples per mesh cycle of a DTE excitation or output grid.
pub const MAX_SAMPLES_PER_MESH: usize = 4096;
/// Samples per basic mesh period of one dynamic run (samples_per_mesh x z1 x revs).
pub const MAX_DTE_SAMPLES: usize = 1 << 20;
/// Working memory of one dynamic run per sample (measured: 204,800 samples, 78 MB peak).
pub const DTE_BYTES_PER_SAMPLE: f64 = 300.0;
/// Time of one dynamic run per sample (measured: 1.1 s for 204,800 samples, debug).
pub const DTE_SECONDS_PER_SAMPLE: f64 = 5.0e-6;
/// Speeds in one sweep.
pub const MAX_SPEEDS: usize = 10_000;
/// Speeds x samples per basic period of a sweep (every run is kept and written).
pub const MAX_SWEEP_SAMPLES: usize = 1 << 23;
/// Memory held plus bytes written per sample of a sweep (measured: 9 speeds x 204,800 samples,
/// 235 MB peak, 196 MB written).
pub const SWEEP_BYTES_PER_SAMPLE: f64 = 230.0;
/// Pinion speed [Hz] (600,000 rpm; above any gear).
pub const MAX_SPEED_HZ: f64 = 1.0e4;
/// Slowest running speed [Hz] of a dynamic run (one revolution in 17 minutes).
pub const MIN_SPEED_HZ: f64 = 1.0e-3;
/// Positions per mesh cycle of the static solver.
pub const MAX_POSITIONS_PER_MESH: usize = 8192;
/// Face slices of the static solver.
pub const MAX_FACE_SLICES: usize = 64;
/// Positions per basic mesh period of one static solve (positions_per_mesh x lcm(z1, z2)).
pub const MAX_STE_POSITIONS: usize = 1 << 20;
/// Static solve cost per position (measured: decks/rigs/thesis-steel-32-49.toml, 401,408
/// positions, 298 MB peak, 1.9 s).
pub const STE_BYTES_PER_POSITION: f64 = 750.0;
pub const STE_SECONDS_PER_POSITION: f64 = 5.0e-6;
/// Torques in one static sweep.
pub const MAX_TORQUES: usize = 10_000;
/// Torques x positions of a static sweep (each run writes its record and tables).
pub const MAX_TORQUE_SWEEP_POSITIONS: usize = 1 << 23;
/// Bytes written per position of a static run (measured: 95 MB of record, tables and plots
/// for the 401,408 positions above).
pub const STE_WRITTEN_BYTES_PER_POSITION: f64 = 240.0;
/// Encoder lines per revolution.
pub const MAX_LINES_PER_REV: u32 = 1 << 20;
/// Samples per revolution of a TE grid (te-from-edges, spectra).
pub const MAX_SAMPLES_PER_REV: usize = 1 << 16;
/// Samples of one TE record or TE grid (rows of a te-record, samples_per_rev x revolutions).
pub const MAX_RECORD_SAMPLES: usize = 1 << 22;
/// Memory per sample of TE-from-edges processing (grid, interpolation, FFT detrend).
pub const RECORD_BYTES_PER_SAMPLE: f64 = 200.0;
/// Samples of the rebuilt pulse trains of one demodulation (record duration x sample rate).
pub const MAX_DEMOD_SAMPLES: usize = 1 << 23;
/// Memory per demodulation sample (two channels: pulse train, analytic signal, phase).
pub const DEMOD_BYTES_PER_SAMPLE: f64 = 100.0;
/// Edges per shaft of one encoder-edges file.
pub const MAX_EDGES: usize = 1 << 24;
/// Ratio between consecutive edge intervals of one shaft beyond which (or below whose
/// reciprocal) a pulse is missing or doubled.
pub const PULSE_INTERVAL_RATIO: f64 = 1.5;
/// Declared encoder lines must match the edge rate within this fraction.
pub const LINES_RATE_TOLERANCE: f64 = 0.01;
/// Largest |TE| a record may hold [arcsec]: one radian, beyond any mesh.
// The value of `formats::te_record::ARCSEC_PER_RAD`, written out: `limits` sits below
// `formats` in the module order (a unit test holds the two equal).
pub const MAX_TE_ARCSEC: f64 = 206_264.806_247_096_36;

/// An accepted range of a physical real.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub min: f64,
    pub max: f64,
    pub unit: &'static str,
    /// Whether `min` itself is accepted (0 for optional extras).
    pub min_inclusive: bool,
}

const fn open(min: f64, max: f64, unit: &'static str) -> Range {
    Range {
        min,
        max,
        unit,
        min_inclusive: false,
    }
}
const fn closed(min: f64, max: f64, unit: &'static str) -> Range {
    Range {
        min,
        max,
        unit,
        min_inclusive: true,
    }
}

/// Radii (base radius of a DTE file) [m].
pub const RADIUS_M: Range = closed(1.0e-4, 10.0, "m");
/// Normal module [m].
pub const MODULE_M: Range = closed(1.0e-5, 1.0, "m");
/// Face width [m].
pub const FACE_WIDTH_M: Range = closed(1.0e-5, 10.0, "m");
/// Masses [kg].
pub const MASS_KG: Range = closed(1.0e-6, 1.0e5, "kg");
/// Extra (collar) masses [kg].
pub const EXTRA_MASS_KG: Range = closed(0.0, 1.0e5, "kg");
/// Polar inertias [kg m^2].
pub const INERTIA_KG_M2: Range = closed(1.0e-12, 1.0e5, "kg m^2");
/// Extra (collar) inertias [kg m^2].
pub const EXTRA_INERTIA_KG_M2: Range = closed(0.0, 1.0e5, "kg m^2");
/// Linear stiffnesses [N/m].
pub const STIFFNESS_N_PER_M: Range = closed(1.0, 1.0e13, "N/m");
/// Torsional stiffnesses [N m/rad].
pub const TORSIONAL_N_M_PER_RAD: Range = closed(1.0e-3, 1.0e10, "N m/rad");
/// Damping ratios.
pub const DAMPING_RATIO: Range = closed(0.0, 10.0, "");
/// Speed-controller dashpot [N m s/rad].
pub const DASHPOT_N_M_S_PER_RAD: Range = closed(1.0e-9, 1.0e12, "N m s/rad");
/// Pinion torque [N m] (0 allowed where the file says so).
pub const TORQUE_NM: Range = closed(0.0, 1.0e7, "N m");
/// Pinion torque of a run [N m] (the pinion drives).
pub const DRIVING_TORQUE_NM: Range = open(0.0, 1.0e7, "N m");
/// Speed of a dynamic run [Hz].
pub const RUN_SPEED_HZ: Range = closed(MIN_SPEED_HZ, MAX_SPEED_HZ, "Hz");
/// Speed stated by a record (0 = static) [Hz].
pub const RECORD_SPEED_HZ: Range = closed(0.0, MAX_SPEED_HZ, "Hz");
/// Geometric errors along the line of action (flank, pitch, runout) [m].
pub const ERROR_M: Range = closed(-1.0e-2, 1.0e-2, "m");
/// Mean mesh stiffness of a rig table [N/m per m of face].
pub const STIFFNESS_N_PER_M2: Range = closed(1.0, 1.0e15, "N/m^2");

impl Range {
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && v <= self.max && (v > self.min || (self.min_inclusive && v == self.min))
    }
    /// `Ok(v)` inside the range, else a message stating the range.
    pub fn check(&self, v: f64) -> Result<f64, String> {
        if self.contains(v) {
            return Ok(v);
        }
        let u = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let lo = if self.min_inclusive { "[" } else { "(" };
        Err(format!(
            "{}{u} is outside the accepted range {lo}{:e}, {:e}]{u}",
            num(v),
            self.min,
            self.max
        ))
    }
}

/// A number as a person would write it: plain in [1e-4, 1e6), else in exponent form (a 1e-200
/// radius is not printed with 200 zeros).
pub fn num(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// "1.2 GB" style size.
pub fn human_bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.0} MB", b / 1e6)
    } else {
        format!("{:.0} kB", (b / 1e3).max(1.0))
    }
}

/// "3 min" style duration.
pub fn human_seconds(s: f64) -> String {
    if s >= 3600.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s >= 60.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{s:.1} s")
    }
}

/// Samples per basic mesh period: per_mesh x lcm(z1, z2), saturating (no overflow on absurd
/// input).
pub fn basic_period_samples(per_mesh: usize, z1: u32, z2: u32) -> u128 {
    let (a, b) = (z1 as u128, z2 as u128);
    let mut g = (a, b);
    while g.1 != 0 {
        g = (g.1, g.0 % g.1);
    }
    let lcm = a.checked_div(g.0).map_or(0, |q| q * b);
    per_mesh as u128 * lcm
}

/// The size error: what was asked, the limit, and what it would cost.
pub fn too_large(
    what: &str,
    asked: u128,
    limit: usize,
    bytes_per: f64,
    seconds_per: Option<f64>,
) -> String {
    let n = asked as f64;
    let time = seconds_per
        .map(|s| format!(", about {}", human_seconds(n * s)))
        .unwrap_or_default();
    format!(
        "{what} = {asked} exceeds the limit {limit} (the request needs about {}{time}; \
         limits in docs/LIMITS.md)",
        human_bytes(n * bytes_per)
    )
}

/// Check the samples of one dynamic run.
pub fn check_dte_samples(samples: u128) -> Result<usize, String> {
    if samples > MAX_DTE_SAMPLES as u128 {
        return Err(too_large(
            "samples per basic mesh period (samples_per_mesh x pinion teeth x pinion revs)",
            samples,
            MAX_DTE_SAMPLES,
            DTE_BYTES_PER_SAMPLE,
            Some(DTE_SECONDS_PER_SAMPLE),
        ));
    }
    Ok(samples as usize)
}

/// Check a sweep of runs: their count, and the total samples (or positions) it holds and
/// writes.
struct Sweep {
    /// Plural noun of a run: "speeds", "torques".
    runs: &'static str,
    /// Samples (positions) of a run.
    unit: &'static str,
    max_runs: usize,
    max_total: usize,
    bytes_per: f64,
    seconds_per: f64,
}

impl Sweep {
    fn check(&self, runs: usize, per_run: usize) -> Result<(), String> {
        let Sweep {
            runs: noun, unit, ..
        } = self;
        if runs > self.max_runs {
            return Err(format!(
                "{runs} {noun} exceed the limit {} (docs/LIMITS.md)",
                self.max_runs
            ));
        }
        let total = runs as u128 * per_run as u128;
        if total > self.max_total as u128 {
            return Err(too_large(
                &format!("{noun} x {unit} per run ({runs} x {per_run})"),
                total,
                self.max_total,
                self.bytes_per,
                Some(self.seconds_per),
            ));
        }
        Ok(())
    }
}

/// Check a speed sweep: count and total samples.
pub fn check_speed_sweep(speeds: usize, samples_per_run: usize) -> Result<(), String> {
    Sweep {
        runs: "speeds",
        unit: "samples",
        max_runs: MAX_SPEEDS,
        max_total: MAX_SWEEP_SAMPLES,
        bytes_per: SWEEP_BYTES_PER_SAMPLE,
        seconds_per: DTE_SECONDS_PER_SAMPLE,
    }
    .check(speeds, samples_per_run)
}

/// Check the positions of one static solve.
pub fn check_ste_positions(positions: u128) -> Result<usize, String> {
    if positions > MAX_STE_POSITIONS as u128 {
        return Err(too_large(
            "positions per basic mesh period (positions_per_mesh x lcm(pinion teeth, gear teeth))",
            positions,
            MAX_STE_POSITIONS,
            STE_BYTES_PER_POSITION,
            Some(STE_SECONDS_PER_POSITION),
        ));
    }
    Ok(positions as usize)
}

/// Check a static torque sweep: count and total positions written.
pub fn check_torque_sweep(torques: usize, positions_per_run: usize) -> Result<(), String> {
    Sweep {
        runs: "torques",
        unit: "positions",
        max_runs: MAX_TORQUES,
        max_total: MAX_TORQUE_SWEEP_POSITIONS,
        bytes_per: STE_WRITTEN_BYTES_PER_POSITION,
        seconds_per: STE_SECONDS_PER_POSITION,
    }
    .check(torques, positions_per_run)
}

/// Check the samples of a TE grid or record.
pub fn check_record_samples(what: &str, samples: u128) -> Result<usize, String> {
    if samples > MAX_RECORD_SAMPLES as u128 {
        return Err(too_large(
            what,
            samples,
            MAX_RECORD_SAMPLES,
            RECORD_BYTES_PER_SAMPLE,
            None,
        ));
    }
    Ok(samples as usize)
}

/// Check a finite summary statistic before it is printed or written.
pub fn finite(what: &str, v: f64) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!(
            "{what} is {v}: the input holds values too large to combine (check the record)"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_refuse_non_finite_and_absurd_values() {
        assert!(RADIUS_M.contains(0.0463));
        assert!(!RADIUS_M.contains(1e-200));
        assert!(!RADIUS_M.contains(f64::NAN));
        assert!(!RUN_SPEED_HZ.contains(1e308));
        assert!(EXTRA_MASS_KG.contains(0.0));
        assert!(!DRIVING_TORQUE_NM.contains(0.0));
        let m = RADIUS_M.check(1e-200).unwrap_err();
        assert!(m.contains("1e-200 m") && m.contains("[1e-4, 1e1] m"), "{m}");
    }

    #[test]
    fn max_te_is_one_radian() {
        assert_eq!(MAX_TE_ARCSEC, crate::formats::te_record::ARCSEC_PER_RAD);
    }

    #[test]
    fn basic_period_samples_is_per_mesh_times_lcm() {
        // 32:49 coprime: lcm 1568.
        assert_eq!(basic_period_samples(64, 32, 49), 64 * 1568);
        assert_eq!(basic_period_samples(64, 32, 32), 64 * 32);
        assert_eq!(
            basic_period_samples(usize::MAX, u32::MAX, u32::MAX - 1),
            usize::MAX as u128 * (u32::MAX as u128 * (u32::MAX as u128 - 1))
        );
    }

    #[test]
    fn size_errors_state_limit_and_cost() {
        let m = check_dte_samples(100_000_000 * 32).unwrap_err();
        assert!(m.contains("exceeds the limit 1048576"), "{m}");
        assert!(m.contains("GB"), "{m}");
        assert!(check_speed_sweep(41, 2048).is_ok());
        assert!(check_speed_sweep(MAX_SPEEDS + 1, 8).is_err());
    }
}
