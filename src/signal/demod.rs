//! TE by phase demodulation of the encoder signal (thesis section 5.4), for comparison with
//! pulse timing on the same edges.
//!
//! 1. Pulse train: each shaft's encoder signal is rebuilt from its edges as the square wave of a
//!    divided carrier (a counter toggling every d/2 lines, d = lines / carrier_per_rev; thesis
//!    225/rev from 3600 lines, d = 16), sampled at `fs` = `oversample` x the faster carrier.
//!    Sampling is anti-aliased exactly: each sample is the square wave smoothed by a centred
//!    cubic B-spline of width 4/fs (the step response is a closed-form quartic), so harmonics of
//!    the carrier fold back attenuated by sinc^4 (~1e-6 at 16x) instead of jittering the edges
//!    by up to a sample; a 5-tap equalizer then undoes the spline's in-band droop.
//! 2. Demodulation, per shaft at its own carrier f_c:
//!    - Hilbert: one-sided FFT band-pass [f_c - B, f_c + B] with raised-cosine skirts down to 0
//!      and 2 f_c (removing DC and the third harmonic), inverse FFT -> analytic signal, phase
//!      unwrapped at the full rate;
//!    - zoom: mix with exp(-j 2 pi f_c t), Kaiser low-pass (passband B, stopband 2 f_c - B,
//!      120 dB), decimate, unwrap, add back 2 pi f_c t (the residual carrier is what the
//!      thesis removes by detrending; here it is removed exactly).
//!
//!    Carrier phase Phi = arg + pi/2 (square wave high on [0, pi)), shaft angle
//!    theta = Phi d / lines; the 2 pi ambiguity is fixed from the edge count.
//! 3. TE(t) = R theta_g(t) - theta_p(t) at the common sample instants, resampled onto the
//!    uniform pinion-angle grid with theta_p(t) as abscissa, then mean and trend removed.
//!
//! The one-sided TE bandwidth is B = `band_fraction` x the slower carrier. The rebuilt square
//! wave is neutral (50 % duty by construction, no even harmonics), so the band may reach up to
//! the carrier itself (Sweeney & Randall 1996, thesis section 5.4.2; half the carrier only for
//! a non-neutral wave); the default 3/4 leaves a quarter of the carrier for the filter skirts:
//! 169 pinion orders at 225/rev for 1:1, 110 for 32:49 (the gear carrier is 147 pinion
//! orders).

use super::interp::{interp_sorted, Interp};
use super::te::{finish, AngleGrid, Method, TeTrace};
use super::{input_err, SignalError};
use crate::formats::encoder_edges::EncoderEdges;
use crate::limits;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;
use std::f64::consts::{PI, TAU};

/// Options of the demodulation methods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DemodOptions {
    /// Divided carrier, cycles per revolution of each shaft (must divide its line count).
    pub carrier_per_rev: u32,
    /// Sample rate as a multiple of the faster carrier frequency.
    pub oversample: f64,
    /// One-sided TE bandwidth as a fraction of the slower carrier.
    pub band_fraction: f64,
}

impl Default for DemodOptions {
    fn default() -> Self {
        DemodOptions {
            carrier_per_rev: 225,
            oversample: 16.0,
            band_fraction: 0.75,
        }
    }
}

impl DemodOptions {
    /// The one-sided TE band in pinion orders for a gear pair (what the demodulated TE keeps).
    pub fn band_pinion_orders(&self, pinion_teeth: u32, gear_teeth: u32) -> f64 {
        let slower = if gear_teeth >= pinion_teeth {
            pinion_teeth as f64 / gear_teeth as f64
        } else {
            1.0
        };
        self.band_fraction * self.carrier_per_rev as f64 * slower
    }
}

/// Square-wave transitions of the divided carrier: (time [s], +1 rising / -1 falling).
/// Divider 1 places each falling edge midway between rising edges (50 % duty assumed).
pub fn divided_transitions(times: &[f64], divider: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * times.len() / divider.max(1) + 2);
    if divider <= 1 {
        for k in 0..times.len().saturating_sub(1) {
            out.push((times[k], 1.0));
            out.push((0.5 * (times[k] + times[k + 1]), -1.0));
        }
    } else {
        let half = divider / 2;
        let mut k = 0;
        while k + half < times.len() {
            out.push((times[k], 1.0));
            out.push((times[k + half], -1.0));
            k += divider;
        }
    }
    out
}

/// CDF of the centred cubic B-spline (support [-2, 2]).
#[inline]
fn bspline_cdf(u: f64) -> f64 {
    if u <= -2.0 {
        0.0
    } else if u <= -1.0 {
        (2.0 + u).powi(4) / 24.0
    } else if u <= 0.0 {
        let v = -u;
        0.5 - (2.0 * v / 3.0 - v * v * v / 3.0 + v.powi(4) / 8.0)
    } else if u <= 1.0 {
        0.5 + (2.0 * u / 3.0 - u * u * u / 3.0 + u.powi(4) / 8.0)
    } else if u < 2.0 {
        1.0 - (2.0 - u).powi(4) / 24.0
    } else {
        1.0
    }
}

/// Sample the square wave with `transitions` (low before the first) at t_n = t0 + n / fs,
/// n = 0..n, anti-aliased by a cubic B-spline of width 4 / fs; the result has its 0.5 mean
/// level removed (values in [-0.5, 0.5]).
pub fn pulse_train(transitions: &[(f64, f64)], t0: f64, fs: f64, n: usize) -> Vec<f64> {
    let mut diff = vec![0.0; n + 1];
    let mut part = vec![0.0; n];
    for &(tau, s) in transitions {
        let u = (tau - t0) * fs;
        // Full contribution from the first sample at or beyond u + 2.
        let full = (u + 2.0).ceil();
        if full <= 0.0 {
            diff[0] += s;
            continue;
        }
        let full = full as usize;
        if full <= n {
            diff[full] += s;
        }
        let lo = (u - 2.0).floor().max(0.0) as usize;
        for (i, p) in part.iter_mut().enumerate().take(full.min(n)).skip(lo) {
            *p += s * bspline_cdf(i as f64 - u);
        }
    }
    let mut level = 0.0;
    let mut y = Vec::with_capacity(n);
    for i in 0..n {
        level += diff[i];
        y.push(level + part[i] - 0.5);
    }
    equalize_bspline(&y)
}

/// Undo the cubic B-spline's low-pass droop sinc^4(f / fs) in the band of interest with a
/// symmetric 5-tap FIR matching 1 / sinc^4 to fourth order in f / fs
/// (1 + (2/3) u + (11/45) u^2, u = (pi f / fs)^2). Without it the droop's curvature makes the
/// upper and lower modulation sidebands unequal and scales phase modulation at order k by
/// -(2 pi^2 / 3) (k / samples per rev)^2: 5e-4 for the mesh order at 16x oversampling, i.e.
/// 0.02 arcsec RMS on a 30 arcsec mesh harmonic.
fn equalize_bspline(y: &[f64]) -> Vec<f64> {
    const E0: f64 = 1.0 + 2.0 * (1.0 / 6.0 + 4.0 * E2) - 2.0 * E2;
    const E1: f64 = -1.0 / 6.0 - 4.0 * E2;
    const E2: f64 = 21.0 / 720.0;
    let n = y.len();
    (0..n)
        .map(|i| {
            let at = |k: isize| y[(i as isize + k).clamp(0, n as isize - 1) as usize];
            E0 * y[i] + E1 * (at(-1) + at(1)) + E2 * (at(-2) + at(2))
        })
        .collect()
}

fn is_5_smooth(mut n: usize) -> bool {
    if n == 0 {
        return false;
    }
    for p in [2, 3, 5] {
        while n.is_multiple_of(p) {
            n /= p;
        }
    }
    n == 1
}

fn next_5_smooth(n: usize) -> usize {
    let mut m = n.max(1);
    while !is_5_smooth(m) {
        m += 1;
    }
    m
}

/// Analytic signal of the band [fc - b, fc + b] (raised-cosine skirts of width `w` on both
/// sides) of `x` sampled at `fs`, by FFT; `x` is zero-padded to a 5-smooth length.
pub fn hilbert_band(x: &[f64], fs: f64, fc: f64, b: f64, w: f64) -> Vec<Complex<f64>> {
    let n = next_5_smooth(x.len());
    let mut buf: Vec<Complex<f64>> = x.iter().map(|&v| Complex::new(v, 0.0)).collect();
    buf.resize(n, Complex::new(0.0, 0.0));
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(n).process(&mut buf);
    let df = fs / n as f64;
    for (k, c) in buf.iter_mut().enumerate() {
        let f = k as f64 * df;
        let gain = if k == 0 || 2 * k >= n {
            0.0
        } else {
            let d = (f - fc).abs();
            if d <= b {
                2.0
            } else if d < b + w {
                1.0 + (PI * (d - b) / w).cos()
            } else {
                0.0
            }
        };
        *c *= gain / n as f64;
    }
    planner.plan_fft_inverse(n).process(&mut buf);
    buf.truncate(x.len());
    buf
}

fn bessel_i0(x: f64) -> f64 {
    let mut sum = 1.0;
    let mut term = 1.0;
    let q = x * x / 4.0;
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// Kaiser-window low-pass FIR (odd length, unit DC gain) with passband edge `pass` and
/// stopband edge `stop` [Hz] at rate `fs`, `atten_db` stopband attenuation.
pub fn kaiser_lowpass(fs: f64, pass: f64, stop: f64, atten_db: f64) -> Vec<f64> {
    let dw = (stop - pass) / fs;
    let mut len = ((atten_db - 7.95) / (14.36 * dw)).ceil() as usize + 1;
    if len.is_multiple_of(2) {
        len += 1;
    }
    let beta = if atten_db > 50.0 {
        0.1102 * (atten_db - 8.7)
    } else if atten_db >= 21.0 {
        0.5842 * (atten_db - 21.0).powf(0.4) + 0.07886 * (atten_db - 21.0)
    } else {
        0.0
    };
    let fcut = 0.5 * (pass + stop) / fs;
    let m = (len - 1) as f64 / 2.0;
    let i0b = bessel_i0(beta);
    let mut h: Vec<f64> = (0..len)
        .map(|i| {
            let t = i as f64 - m;
            let sinc = if t == 0.0 {
                2.0 * fcut
            } else {
                (TAU * fcut * t).sin() / (PI * t)
            };
            let r = t / m;
            sinc * bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / i0b
        })
        .collect();
    let s: f64 = h.iter().sum();
    for v in &mut h {
        *v /= s;
    }
    h
}

/// Zoom (complex) demodulation: mix `x` with exp(-j 2 pi f0 t_n), low-pass with `h` and keep
/// every `decim`-th output where the filter fits. Returns (sample index, baseband value).
pub fn zoom(x: &[f64], fs: f64, f0: f64, h: &[f64], decim: usize) -> Vec<(usize, Complex<f64>)> {
    let n = x.len();
    let l = h.len();
    let half = (l - 1) / 2;
    let dph = TAU * f0 / fs;
    let y: Vec<Complex<f64>> = x
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let ph = (i as f64 * dph).rem_euclid(TAU);
            Complex::new(v * ph.cos(), -v * ph.sin())
        })
        .collect();
    let mut out = Vec::with_capacity(n / decim.max(1) + 1);
    let mut c = half;
    while c + half < n {
        let seg = &y[c - half..=c + half];
        let mut acc = Complex::new(0.0, 0.0);
        for (a, &b) in seg.iter().zip(h.iter()) {
            acc += a * b;
        }
        out.push((c, acc));
        c += decim.max(1);
    }
    out
}

/// Shaft angle [rad] from a linear interpolation of its edge count at time `t` (coarse; used to
/// resolve the 2 pi ambiguity).
fn coarse_angle(times: &[f64], lines: u32, t: f64) -> f64 {
    let k = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1) - 1;
    let u = (t - times[k]) / (times[k + 1] - times[k]);
    TAU * (k as f64 + u) / lines as f64
}

/// Demodulated shaft angle of one channel.
struct Channel {
    /// Sample indices of the kept samples.
    idx: Vec<usize>,
    /// Shaft angle [rad] at those samples.
    theta: Vec<f64>,
}

#[allow(clippy::too_many_arguments)]
fn demodulate_channel(
    times: &[f64],
    lines: u32,
    divider: usize,
    t0: f64,
    fs: f64,
    n: usize,
    fc: f64,
    band: f64,
    method: Method,
    decim: usize,
    taper: usize,
    fir: &[f64],
) -> Channel {
    let tr = divided_transitions(times, divider);
    let mut x = pulse_train(&tr, t0, fs, n);
    let scale = divider as f64 / lines as f64;
    let (idx, mut psi): (Vec<usize>, Vec<f64>) = match method {
        Method::Hilbert => {
            // A raised-cosine taper inside the discarded margin removes the wrap-around jump.
            for i in 0..taper.min(n / 2) {
                let g = 0.5 * (1.0 - (PI * i as f64 / taper as f64).cos());
                x[i] *= g;
                x[n - 1 - i] *= g;
            }
            let z = hilbert_band(&x, fs, fc, band, fc - band);
            let mut ph: Vec<f64> = z.iter().map(|c| c.arg()).collect();
            super::unwrap_phase(&mut ph);
            let d = decim.max(1);
            (0..n).step_by(d).map(|i| (i, ph[i])).unzip()
        }
        _ => {
            let z = zoom(&x, fs, fc, fir, decim);
            let (idx, mut ph): (Vec<usize>, Vec<f64>) =
                z.iter().map(|(i, c)| (*i, c.arg())).unzip();
            super::unwrap_phase(&mut ph);
            let dph = TAU * fc / fs;
            for (p, &i) in ph.iter_mut().zip(&idx) {
                *p += i as f64 * dph;
            }
            (idx, ph)
        }
    };
    for p in &mut psi {
        *p = (*p + 0.5 * PI) * scale;
    }
    // Fix the 2 pi ambiguity at the middle sample from the edge count.
    if let Some(mid) = idx.len().checked_div(2).filter(|_| !idx.is_empty()) {
        let t = t0 + idx[mid] as f64 / fs;
        let coarse = coarse_angle(times, lines, t);
        let cycle = TAU * scale;
        let m = ((coarse - psi[mid]) / cycle).round();
        for p in &mut psi {
            *p += m * cycle;
        }
    }
    Channel { idx, theta: psi }
}

/// Mean shaft frequency [Hz] from edge times.
fn shaft_hz(times: &[f64], lines: u32) -> f64 {
    let n = times.len();
    (n - 1) as f64 / ((times[n - 1] - times[0]) * lines as f64)
}

fn divider(lines: u32, carrier: u32, shaft: &str) -> Result<usize, SignalError> {
    if carrier == 0 || !lines.is_multiple_of(carrier) {
        return Err(input_err(format!(
            "carrier {carrier}/rev does not divide the {shaft} encoder's {lines} lines/rev"
        )));
    }
    let d = (lines / carrier) as usize;
    if d > 1 && !d.is_multiple_of(2) {
        return Err(input_err(format!(
            "divider {d} (= {lines} lines / {carrier} carrier) must be 1 or even"
        )));
    }
    Ok(d)
}

/// TE by Hilbert or zoom demodulation of the reconstructed pulse trains on `grid` (plan it with
/// a margin, e.g. `TeOptions { margin_revs: 0.1, .. }`, so the filter transients at the record
/// ends stay outside).
pub fn te_by_demodulation(
    e: &EncoderEdges,
    grid: &AngleGrid,
    method: Method,
    opts: &DemodOptions,
    rule: Interp,
) -> Result<TeTrace, SignalError> {
    if method == Method::Timing {
        return Err(input_err(
            "te_by_demodulation: use te_by_timing for pulse timing",
        ));
    }
    if e.input_s.len() < 64 || e.output_s.len() < 64 {
        return Err(input_err("demodulation needs at least 64 edges per shaft"));
    }
    let ok = opts.oversample >= 6.0 && opts.band_fraction > 0.0 && opts.band_fraction < 1.0;
    if !ok {
        return Err(input_err(
            "demodulation needs oversample >= 6 and 0 < band_fraction < 1",
        ));
    }
    let dp = divider(e.lines_input, opts.carrier_per_rev, "input")?;
    let dg = divider(e.lines_output, opts.carrier_per_rev, "output")?;
    let fcp = shaft_hz(&e.input_s, e.lines_input) * opts.carrier_per_rev as f64;
    let fcg = shaft_hz(&e.output_s, e.lines_output) * opts.carrier_per_rev as f64;
    let fs = opts.oversample * fcp.max(fcg);
    let band = opts.band_fraction * fcp.min(fcg);
    let t_first = e.input_s[0].max(e.output_s[0]);
    let t_last = e.input_s[e.input_s.len() - 1].min(e.output_s[e.output_s.len() - 1]);
    let t0 = t_first + 3.0 / fs;
    let n = ((t_last - 3.0 / fs - t0) * fs).floor().max(0.0);
    // Bounded before the pulse trains are allocated (f64 first: an absurd oversample would
    // saturate the cast).
    if n.is_nan() || n > limits::MAX_DEMOD_SAMPLES as f64 {
        return Err(input_err(limits::too_large(
            &format!(
                "demodulation samples ({:.0} s x oversample {} x carrier {:.0} Hz)",
                t_last - t_first,
                opts.oversample,
                fcp.max(fcg)
            ),
            if n.is_finite() { n as u128 } else { u128::MAX },
            limits::MAX_DEMOD_SAMPLES,
            limits::DEMOD_BYTES_PER_SAMPLE,
            None,
        )));
    }
    let n = n as usize;
    // Times at which the pinion passes the grid ends (coarse), to size the taper.
    let lp = e.lines_input as f64;
    let t_at = |phi: f64| {
        let u = phi / TAU * lp;
        let k = (u.floor() as usize).min(e.input_s.len() - 2);
        e.input_s[k] + (u - k as f64) * (e.input_s[k + 1] - e.input_s[k])
    };
    let phi_a = grid.angle(0);
    let phi_b = grid.angle(grid.len.saturating_sub(1));
    let ta = t_at(phi_a);
    let tb = t_at(phi_b);
    let head = ((ta - t0) * fs).floor();
    let tail = ((t0 + n as f64 / fs - tb) * fs).floor();
    if head < 0.0 || tail < 0.0 {
        return Err(input_err(
            "pinion-angle grid extends beyond the edge record",
        ));
    }
    let taper = (0.25 * head.min(tail)) as usize;
    let decim = ((opts.oversample / 8.0).floor() as usize).max(1);
    // One low-pass for both channels (same delay, same output instants), designed for the
    // slower carrier: its image after mixing sits at -2 f_c, the closest of the two.
    let fir = kaiser_lowpass(fs, band, 2.0 * fcp.min(fcg) - band, 120.0);
    // The two channels are independent: demodulate them in parallel.
    let (chp, chg) = rayon::join(
        || {
            demodulate_channel(
                &e.input_s,
                e.lines_input,
                dp,
                t0,
                fs,
                n,
                fcp,
                band,
                method,
                decim,
                taper,
                &fir,
            )
        },
        || {
            demodulate_channel(
                &e.output_s,
                e.lines_output,
                dg,
                t0,
                fs,
                n,
                fcg,
                band,
                method,
                decim,
                taper,
                &fir,
            )
        },
    );
    if chp.idx != chg.idx {
        return Err(input_err("internal: channel sample indices differ"));
    }
    // Transients: Hilbert taper region plus one time constant of the band-pass skirts (the
    // error near the record ends was measured not to rise above the interior level with a
    // quarter of this); the zoom output already excludes the FIR half-length.
    let guard = match method {
        Method::Hilbert => taper + (fs / (fcp.min(fcg) - band)) as usize,
        _ => 0,
    };
    let r = e.ratio();
    let (mut knots, mut te) = (Vec::new(), Vec::new());
    for (k, &i) in chp.idx.iter().enumerate() {
        if i < guard || i + guard >= n {
            continue;
        }
        knots.push(chp.theta[k]);
        te.push(r * chg.theta[k] - chp.theta[k]);
    }
    if knots.len() < 8 {
        return Err(input_err("too few demodulated samples"));
    }
    if knots.windows(2).any(|w| w[1] <= w[0]) {
        return Err(input_err(
            "demodulated pinion angle is not increasing (carrier too low for the modulation?)",
        ));
    }
    if knots[0] > phi_a || knots[knots.len() - 1] < phi_b {
        return Err(input_err(format!(
            "demodulation transients reach into the pinion-angle grid [{phi_a:.3}, {phi_b:.3}] rad \
             (valid [{:.3}, {:.3}] rad): plan the grid with a larger margin",
            knots[0],
            knots[knots.len() - 1]
        )));
    }
    let raw = interp_sorted(&knots, &te, &grid.angles(), rule);
    finish(method, *grid, raw, e.pinion_teeth, e.gear_teeth)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bspline_cdf_is_continuous_and_symmetric() {
        for &u in &[-2.0, -1.5, -1.0, -0.3, 0.0, 0.7, 1.0, 1.9] {
            let a = bspline_cdf(u);
            assert!((a + bspline_cdf(-u) - 1.0).abs() < 1e-14, "{u}");
            assert!((bspline_cdf(u + 1e-9) - a).abs() < 1e-8);
        }
        assert_eq!(bspline_cdf(-2.0), 0.0);
        assert_eq!(bspline_cdf(2.0), 1.0);
    }

    #[test]
    fn pulse_train_area_matches_duty() {
        // A square wave of period 10 samples, 50 % duty: mean level 0 after removing 0.5.
        let tr: Vec<(f64, f64)> = (0..100)
            .flat_map(|k| {
                [
                    (k as f64 * 10.0 + 0.37, 1.0),
                    (k as f64 * 10.0 + 5.37, -1.0),
                ]
            })
            .collect();
        let x = pulse_train(&tr, 0.0, 1.0, 900);
        let m = x[100..800].iter().sum::<f64>() / 700.0;
        assert!(m.abs() < 1e-12, "{m}");
        // The droop equalizer overshoots the edges a little (it sharpens them).
        assert!(x.iter().all(|v| (-0.75..=0.75).contains(v)));
    }

    #[test]
    fn equalized_pulse_train_has_the_square_waves_fundamental() {
        // Square wave of period 16 samples (the default 16x oversampling): fundamental
        // amplitude 2 / pi; the raw cubic B-spline sampling would give sinc^4(1/16) = 0.974 of
        // it, the equalizer brings it back to within 1e-4.
        let tr: Vec<(f64, f64)> = (0..110)
            .flat_map(|k| {
                [
                    (k as f64 * 16.0 + 0.37, 1.0),
                    (k as f64 * 16.0 + 8.37, -1.0),
                ]
            })
            .collect();
        let x = pulse_train(&tr, 0.0, 1.0, 1760);
        let seg = &x[80..80 + 1600];
        let (mut re, mut im) = (0.0, 0.0);
        for (i, v) in seg.iter().enumerate() {
            let w = TAU * i as f64 / 16.0;
            re += v * w.cos();
            im += v * w.sin();
        }
        let amp = 2.0 * (re * re + im * im).sqrt() / 1600.0;
        assert!(
            (amp / (2.0 / PI) - 1.0).abs() < 1e-4,
            "{}",
            amp / (2.0 / PI)
        );
    }

    #[test]
    fn kaiser_meets_its_stopband() {
        let fs = 16.0;
        let h = kaiser_lowpass(fs, 0.5, 1.5, 120.0);
        let gain = |f: f64| {
            let (mut re, mut im) = (0.0, 0.0);
            let m = (h.len() - 1) as f64 / 2.0;
            for (i, v) in h.iter().enumerate() {
                let w = TAU * f / fs * (i as f64 - m);
                re += v * w.cos();
                im += v * w.sin();
            }
            (re * re + im * im).sqrt()
        };
        assert!((gain(0.0) - 1.0).abs() < 1e-12);
        assert!((gain(0.5) - 1.0).abs() < 1e-5, "{}", gain(0.5));
        for f in [1.5, 2.0, 3.0, 5.0, 7.9] {
            assert!(gain(f) < 2e-6, "{f}: {}", gain(f));
        }
    }
}
