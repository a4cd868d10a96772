//! Edges to TE by pulse timing, on a uniform pinion-angle grid.
//!
//! Edge k of a shaft is at encoder angle 2 pi k / lines (counted from the index). For each grid
//! angle phi_j = 2 pi j / S the pinion passes it at time t_j, interpolated from the pinion edge
//! times (uniform knots in angle); the gear angle at t_j is interpolated from the gear edges
//! (non-uniform knots in time). TE_j = R theta_g(t_j) - phi_j, R = z_gear / z_pinion, in
//! arcsec; its mean and linear trend are removed (the trend estimated jointly with the
//! synchronous content, see [`super::detrend_synchronous`]; the mean is kept as
//! [`TeTrace::raw_mean_arcsec`]: the index offset the swap analysis needs).

use super::interp::{eval_uniform, interp_sorted, Interp};
use super::{basic_period_revs, detrend_synchronous, input_err, SignalError, ARCSEC};
use crate::formats::encoder_edges::EncoderEdges;
use crate::formats::te_record::{Source, TeRecord};
use crate::limits;
use std::f64::consts::TAU;

/// How a TE trace was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    Timing,
    Hilbert,
    Zoom,
}

impl Method {
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Timing => "timing",
            Method::Hilbert => "hilbert",
            Method::Zoom => "zoom",
        }
    }
}

/// Options of edge-to-TE processing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TeOptions {
    /// Samples per pinion revolution of the output grid.
    pub samples_per_rev: usize,
    /// Interpolation rule for edge times and angles.
    pub interp: Interp,
    /// Pinion revolutions left unused at each end of the edge record (demodulation
    /// transients); 0 is enough for pulse timing.
    pub margin_revs: f64,
}

impl Default for TeOptions {
    fn default() -> Self {
        TeOptions {
            samples_per_rev: 1024,
            interp: Interp::Cubic,
            margin_revs: 0.0,
        }
    }
}

/// Uniform pinion-angle grid phi_j = 2 pi (start + j) / samples_per_rev, j = 0..len.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AngleGrid {
    pub samples_per_rev: usize,
    pub start: usize,
    pub len: usize,
    /// Pinion revolutions in one basic mesh period.
    pub basic_period_revs: usize,
}

impl AngleGrid {
    pub fn step_rad(&self) -> f64 {
        TAU / self.samples_per_rev as f64
    }
    pub fn angle(&self, j: usize) -> f64 {
        TAU * (self.start + j) as f64 / self.samples_per_rev as f64
    }
    pub fn angles(&self) -> Vec<f64> {
        (0..self.len).map(|j| self.angle(j)).collect()
    }
    /// Pinion revolutions covered.
    pub fn revs(&self) -> usize {
        self.len / self.samples_per_rev.max(1)
    }
}

/// A TE trace on a pinion-angle grid (mean and linear trend removed).
#[derive(Clone, Debug, PartialEq)]
pub struct TeTrace {
    pub method: Method,
    pub grid: AngleGrid,
    /// TE [arcsec] at the grid angles, referred to the pinion.
    pub te_arcsec: Vec<f64>,
    /// Mean of the raw TE [arcsec]: the angle offset of the gear encoder's index relative to
    /// the pinion's (plus the mean deflection).
    pub raw_mean_arcsec: f64,
    /// Removed linear trend [arcsec per pinion revolution].
    pub trend_arcsec_per_rev: f64,
}

impl TeTrace {
    /// As a `te-record/1` record with the metadata of `edges`.
    pub fn to_record(&self, edges: &EncoderEdges) -> TeRecord {
        let encoders = match (&edges.encoder_input, &edges.encoder_output) {
            (Some(a), Some(b)) => Some(format!("{a}/{b}")),
            _ => None,
        };
        TeRecord {
            pinion_teeth: edges.pinion_teeth,
            gear_teeth: edges.gear_teeth,
            pinion_speed_hz: edges.pinion_speed_hz,
            pinion_torque_nm: edges.pinion_torque_nm,
            source: Some(edges.source.unwrap_or(Source::Measured)),
            encoders,
            note: Some(format!(
                "TE from encoder edges by {}; mean {:.3} arcsec and trend {:.4} arcsec/rev removed",
                self.method.as_str(),
                self.raw_mean_arcsec,
                self.trend_arcsec_per_rev
            )),
            extra: vec![("method".into(), self.method.as_str().into())],
            pinion_angle_rad: self.grid.angles(),
            te_arcsec: self.te_arcsec.clone(),
        }
    }
}

fn check_edges(e: &EncoderEdges) -> Result<(), SignalError> {
    if e.input_s.len() < 8 || e.output_s.len() < 8 {
        return Err(input_err("at least 8 edges per shaft are needed"));
    }
    if e.lines_input == 0 || e.lines_output == 0 || e.pinion_teeth == 0 || e.gear_teeth == 0 {
        return Err(input_err("teeth and lines per revolution must be positive"));
    }
    Ok(())
}

/// Pinion angle [rad] at time `t` from the pinion edges (linear; used for coverage only).
fn pinion_angle_at(e: &EncoderEdges, t: f64) -> f64 {
    let ts = &e.input_s;
    let k = ts.partition_point(|&x| x <= t).clamp(1, ts.len() - 1) - 1;
    let u = (t - ts[k]) / (ts[k + 1] - ts[k]);
    TAU * (k as f64 + u) / e.lines_input as f64
}

/// The pinion-angle range [rad] over which both shafts have interpolation knots on both sides.
fn coverage(e: &EncoderEdges) -> (f64, f64) {
    let np = e.input_s.len();
    let ng = e.output_s.len();
    let step = TAU / e.lines_input as f64;
    let lo_p = step * 1.0;
    let hi_p = step * (np - 3) as f64;
    let lo_g = pinion_angle_at(e, e.output_s[1]) + step;
    let hi_g = pinion_angle_at(e, e.output_s[ng - 3]) - step;
    (lo_p.max(lo_g), hi_p.min(hi_g))
}

/// Plan the common pinion-angle grid for one or more edge files (a swap pair uses both): the
/// largest whole number of basic mesh periods inside the range covered by every file, less
/// `margin_revs` at each end; whole pinion revolutions (with a warning) when not even one basic
/// period fits.
pub fn plan_grid(
    files: &[&EncoderEdges],
    opts: &TeOptions,
) -> Result<(AngleGrid, Vec<String>), SignalError> {
    let Some(first) = files.first() else {
        return Err(input_err("no edge file given"));
    };
    if !(64..=limits::MAX_SAMPLES_PER_REV).contains(&opts.samples_per_rev) {
        return Err(input_err(format!(
            "samples_per_rev (--samples-per-rev) {}: expected 64..={}",
            opts.samples_per_rev,
            limits::MAX_SAMPLES_PER_REV
        )));
    }
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for e in files {
        check_edges(e)?;
        let (a, b) = coverage(e);
        lo = lo.max(a);
        hi = hi.min(b);
    }
    let m = opts.margin_revs.max(0.0) * TAU;
    lo += m;
    hi -= m;
    let s = opts.samples_per_rev;
    let step = TAU / s as f64;
    let start = (lo / step).ceil().max(0.0) as usize;
    let end = if hi > 0.0 {
        (hi / step).floor() as usize
    } else {
        0
    };
    let avail = (end + 1).saturating_sub(start);
    let bp = basic_period_revs(first.pinion_teeth, first.gear_teeth);
    let mut warnings = Vec::new();
    let per = bp * s;
    let len = if avail >= per {
        (avail / per) * per
    } else if avail >= s {
        warnings.push(format!(
            "edges cover {:.2} pinion revolutions, less than one basic mesh period ({bp} revolutions); \
             analysing {} whole pinion revolution(s): gear orders are not resolved exactly",
            avail as f64 / s as f64,
            avail / s
        ));
        (avail / s) * s
    } else {
        return Err(input_err(format!(
            "edges cover {:.3} pinion revolutions after margins of {:.2} rev; at least one whole revolution is needed",
            avail as f64 / s as f64,
            opts.margin_revs
        )));
    };
    limits::check_record_samples(
        &format!(
            "TE grid samples (samples_per_rev {s} x {} pinion revolutions covered by the edges)",
            len / s
        ),
        len as u128,
    )
    .map_err(input_err)?;
    Ok((
        AngleGrid {
            samples_per_rev: s,
            start,
            len,
            basic_period_revs: bp,
        },
        warnings,
    ))
}

/// Raw (not detrended) TE [rad] on `grid` from knots: times of uniform pinion angle steps
/// (`pinion_s`, step 2 pi / lines_in) and gear edge times. Shared with the demodulation path
/// through [`finish`].
fn raw_timing(e: &EncoderEdges, grid: &AngleGrid, rule: Interp) -> Vec<f64> {
    let s = grid.samples_per_rev as f64;
    let lp = e.lines_input as f64;
    // Pinion time at each grid angle: the pinion edge times are uniform knots in angle.
    let times: Vec<f64> = (0..grid.len)
        .map(|j| {
            let u = (grid.start + j) as f64 * lp / s;
            eval_uniform(&e.input_s, u, rule)
        })
        .collect();
    // Gear angle (in edge counts) at those times.
    let counts: Vec<f64> = (0..e.output_s.len()).map(|k| k as f64).collect();
    let gear_counts = interp_sorted(&e.output_s, &counts, &times, rule);
    let r = e.ratio();
    let gstep = TAU / e.lines_output as f64;
    gear_counts
        .iter()
        .enumerate()
        .map(|(j, &c)| r * gstep * c - grid.angle(j))
        .collect()
}

/// Detrend a raw TE [rad] into a trace.
pub(crate) fn finish(
    method: Method,
    grid: AngleGrid,
    raw_rad: Vec<f64>,
    pinion_teeth: u32,
    gear_teeth: u32,
) -> Result<TeTrace, SignalError> {
    let mut te: Vec<f64> = raw_rad.into_iter().map(|v| v * ARCSEC).collect();
    let (mean, slope) = detrend_synchronous(&mut te, grid.revs(), pinion_teeth, gear_teeth);
    // Never a non-finite trace (issue 21): everything downstream (RMS, spectra) sums it.
    if let Some(j) = te.iter().position(|v| !v.is_finite()) {
        return Err(input_err(format!(
            "TE by {} is not finite at pinion angle {:.6} rad (edge times inconsistent?)",
            method.as_str(),
            grid.angle(j)
        )));
    }
    Ok(TeTrace {
        method,
        grid,
        te_arcsec: te,
        raw_mean_arcsec: mean,
        trend_arcsec_per_rev: slope * grid.samples_per_rev as f64,
    })
}

/// TE by pulse timing on `grid` (plan it with [`plan_grid`]).
pub fn te_by_timing(
    e: &EncoderEdges,
    grid: &AngleGrid,
    rule: Interp,
) -> Result<TeTrace, SignalError> {
    check_edges(e)?;
    let (lo, hi) = coverage(e);
    if grid.angle(0) < lo - 1e-12 || grid.angle(grid.len.saturating_sub(1)) > hi + 1e-12 {
        return Err(input_err(format!(
            "pinion-angle grid [{:.4}, {:.4}] rad is outside the range covered by the edges [{lo:.4}, {hi:.4}] rad",
            grid.angle(0),
            grid.angle(grid.len.saturating_sub(1))
        )));
    }
    finish(
        Method::Timing,
        *grid,
        raw_timing(e, grid, rule),
        e.pinion_teeth,
        e.gear_teeth,
    )
}
