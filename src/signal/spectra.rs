//! Order-domain analysis of a TE record (te-record/1 on a uniform pinion-angle grid):
//! order spectra for either shaft, synchronous averages (basic mesh period, pinion, gear),
//! high-pass removal of low shaft orders, tooth-mesh band demodulation (McFadden 1986),
//! noise-floor estimate and the table of spectral bands comparison and diagnosis use.
//!
//! Everything works on the whole basic mesh periods of the record (z_gear / gcd pinion
//! revolutions each; whole pinion revolutions, with a warning, when not even one fits). One FFT
//! of that span holds every order exactly: pinion order k is bin k * revs, gear order q is
//! pinion order q z_p / z_g. Averaging over whole basic periods in the angle domain is the
//! same as keeping only those bins, so the gear-synchronous average is computed in the order
//! domain and needs no resampling onto gear angle. Phases refer to angle 0 of the named shaft:
//! the pinion index for the pinion, theta_gear = phi / R for the gear.

use super::{basic_period_revs, input_err, unwrap_phase, Shaft, SignalError};
use crate::dsp::{db, Line};
use crate::formats::te_record::TeRecord;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;
use std::f64::consts::TAU;

/// The part of a record that is analysed: whole basic periods, mean removed.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysed {
    pub pinion_teeth: u32,
    pub gear_teeth: u32,
    pub samples_per_rev: usize,
    /// Pinion revolutions analysed.
    pub revs: usize,
    /// Whole basic mesh periods analysed (0 when only whole revolutions fit).
    pub periods: usize,
    /// Pinion angle of the first sample [rad].
    pub start_rad: f64,
    /// TE [arcsec], mean removed.
    pub te: Vec<f64>,
    pub warnings: Vec<String>,
}

impl Analysed {
    /// z_gear / z_pinion.
    pub fn ratio(&self) -> f64 {
        self.gear_teeth as f64 / self.pinion_teeth as f64
    }
    /// Pinion orders per order of `shaft` (1 for the pinion, z_p / z_g for the gear).
    pub fn pinion_per_shaft_order(&self, shaft: Shaft) -> f64 {
        match shaft {
            Shaft::Pinion => 1.0,
            Shaft::Gear => 1.0 / self.ratio(),
        }
    }
    pub fn teeth(&self, shaft: Shaft) -> u32 {
        match shaft {
            Shaft::Pinion => self.pinion_teeth,
            Shaft::Gear => self.gear_teeth,
        }
    }
    /// Is FFT bin `m` an integer order of `shaft`?
    pub fn is_shaft_bin(&self, m: usize, shaft: Shaft) -> bool {
        let revs = self.revs as u64;
        match shaft {
            Shaft::Pinion => (m as u64).is_multiple_of(revs),
            Shaft::Gear => {
                (m as u64 * self.gear_teeth as u64).is_multiple_of(self.pinion_teeth as u64 * revs)
            }
        }
    }
}

/// Select the whole basic periods of a record (mean removed).
pub fn analysed(rec: &TeRecord) -> Result<Analysed, SignalError> {
    let n = rec.te_arcsec.len();
    if n < 8 || rec.pinion_angle_rad.len() != n {
        return Err(input_err("record has fewer than 8 samples"));
    }
    // The reader's bound, also for records built in memory: with |TE| <= 1 rad every mean,
    // RMS and spectral line below is finite.
    if let Some(j) = rec
        .te_arcsec
        .iter()
        .position(|v| !v.is_finite() || v.abs() > crate::limits::MAX_TE_ARCSEC)
    {
        return Err(input_err(format!(
            "TE sample {j} is {:e} arcsec: not a transmission error (|TE| <= 1 rad)",
            rec.te_arcsec[j]
        )));
    }
    let spr_f = rec.samples_per_rev();
    let spr = spr_f.round();
    if !spr.is_finite() || spr < 8.0 || (spr_f - spr).abs() > 1e-6 * spr {
        return Err(input_err(format!(
            "record has {spr_f:.6} samples per pinion revolution; order analysis needs a whole number"
        )));
    }
    let spr = spr as usize;
    let bp = basic_period_revs(rec.pinion_teeth, rec.gear_teeth);
    let avail = n / spr;
    let mut warnings = Vec::new();
    let (revs, periods) = if avail >= bp {
        let p = avail / bp;
        (p * bp, p)
    } else if avail >= 1 {
        warnings.push(format!(
            "record covers {avail} pinion revolution(s), less than one basic mesh period ({bp}): gear orders fall between bins"
        ));
        (avail, 0)
    } else {
        return Err(input_err(format!(
            "record covers {:.3} pinion revolutions; order analysis needs at least one",
            n as f64 / spr as f64
        )));
    };
    let len = revs * spr;
    if len < n {
        let extra = (n - len) as f64 / spr as f64;
        if extra > 1e-9 {
            warnings.push(format!(
                "analysing the first {revs} pinion revolution(s) ({periods} basic period(s)); {extra:.3} rev left over"
            ));
        }
    }
    let m = rec.te_arcsec[..len].iter().sum::<f64>() / len as f64;
    Ok(Analysed {
        pinion_teeth: rec.pinion_teeth,
        gear_teeth: rec.gear_teeth,
        samples_per_rev: spr,
        revs,
        periods,
        start_rad: rec.pinion_angle_rad[0],
        te: rec.te_arcsec[..len].iter().map(|v| v - m).collect(),
        warnings,
    })
}

/// Single-sided complex coefficients c_m (bin m = pinion order m / revs), referenced to pinion
/// angle 0: the record is sum_m Re(c_m e^{i m phi / revs}).
pub fn coefficients(a: &Analysed) -> Vec<Complex<f64>> {
    let n = a.te.len();
    let mut buf: Vec<Complex<f64>> = a.te.iter().map(|&v| Complex::new(v, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    (0..=n / 2)
        .map(|m| {
            let scale = if m == 0 || (n.is_multiple_of(2) && m == n / 2) {
                1.0
            } else {
                2.0
            };
            let k = m as f64 / a.revs as f64;
            buf[m] * (scale / n as f64) * Complex::from_polar(1.0, -k * a.start_rad)
        })
        .collect()
}

fn line(order: f64, c: Complex<f64>) -> Line {
    Line {
        order,
        amplitude: c.norm(),
        phase: c.arg(),
    }
}

/// An order spectrum: amplitude [arcsec] and phase [rad] against orders of `shaft`.
#[derive(Clone, Debug, PartialEq)]
pub struct OrderSpectrum {
    pub shaft: Shaft,
    /// Pinion revolutions analysed (resolution 1 / revs pinion orders).
    pub pinion_revs: usize,
    /// Orders of `shaft` per pinion order.
    pub orders_per_pinion_order: f64,
    pub lines: Vec<Line>,
    pub warnings: Vec<String>,
}

impl OrderSpectrum {
    /// The line nearest to `order` (of this spectrum's shaft).
    pub fn at(&self, order: f64) -> Option<&Line> {
        let m = (order / self.orders_per_pinion_order * self.pinion_revs as f64).round();
        if m < 0.0 {
            return None;
        }
        self.lines.get(m as usize)
    }
    /// Level of line i in dB re 1 arcsec.
    pub fn db(&self, i: usize) -> f64 {
        self.lines
            .get(i)
            .map(|l| db(l.amplitude, 1.0))
            .unwrap_or(-200.0)
    }
}

/// Order spectrum of a record against orders of `shaft` (whole basic periods).
pub fn order_spectrum(rec: &TeRecord, shaft: Shaft) -> Result<OrderSpectrum, SignalError> {
    let a = analysed(rec)?;
    Ok(spectrum_of(&a, shaft))
}

/// [`order_spectrum`] of an already selected span.
pub fn spectrum_of(a: &Analysed, shaft: Shaft) -> OrderSpectrum {
    let per = 1.0 / a.pinion_per_shaft_order(shaft);
    let c = coefficients(a);
    OrderSpectrum {
        shaft,
        pinion_revs: a.revs,
        orders_per_pinion_order: per,
        lines: c
            .iter()
            .enumerate()
            .map(|(m, &v)| line(m as f64 / a.revs as f64 * per, v))
            .collect(),
        warnings: a.warnings.clone(),
    }
}

/// A shaft-synchronous average over one revolution of `shaft`.
#[derive(Clone, Debug, PartialEq)]
pub struct SyncAverage {
    pub shaft: Shaft,
    pub teeth: u32,
    /// Revolutions of `shaft` averaged.
    pub averages: f64,
    /// Shaft angle [rad] from its index, uniform, one revolution.
    pub angle_rad: Vec<f64>,
    /// Averaged TE [arcsec] (mean removed).
    pub te_arcsec: Vec<f64>,
    /// Integer orders 0..=max of `shaft`, phases referenced to its angle 0.
    pub harmonics: Vec<Line>,
    pub warnings: Vec<String>,
}

/// Synthesize sum_q Re(C_q e^{i q theta}) at `s` uniform angles over one revolution.
pub fn synthesize(harmonics: &[Complex<f64>], s: usize) -> Vec<f64> {
    let mut buf = vec![Complex::new(0.0, 0.0); s];
    for (q, &c) in harmonics.iter().enumerate().skip(1) {
        if q >= s.div_ceil(2) {
            break;
        }
        buf[q] += 0.5 * c;
        buf[s - q] += 0.5 * c.conj();
    }
    FftPlanner::new().plan_fft_inverse(s).process(&mut buf);
    buf.iter().map(|c| c.re).collect()
}

/// Shaft-synchronous average of a record: its integer orders of `shaft` over one revolution of
/// that shaft, `samples_per_rev` of the record per shaft revolution.
pub fn synchronous_average(rec: &TeRecord, shaft: Shaft) -> Result<SyncAverage, SignalError> {
    let a = analysed(rec)?;
    Ok(sync_of(&a, shaft))
}

/// Integer-order coefficients of `shaft` (index = order) from the full coefficient set.
pub fn shaft_coefficients(a: &Analysed, c: &[Complex<f64>], shaft: Shaft) -> Vec<Complex<f64>> {
    let p = a.pinion_per_shaft_order(shaft);
    let s = a.samples_per_rev;
    let mut out = Vec::new();
    let mut q = 0usize;
    loop {
        let m = (q as f64 * p * a.revs as f64).round() as usize;
        if m >= c.len() || 2 * q >= s {
            break;
        }
        out.push(if q == 0 { Complex::new(0.0, 0.0) } else { c[m] });
        q += 1;
    }
    out
}

/// [`synchronous_average`] of an already selected span.
pub fn sync_of(a: &Analysed, shaft: Shaft) -> SyncAverage {
    let c = coefficients(a);
    let h = shaft_coefficients(a, &c, shaft);
    let s = a.samples_per_rev;
    let te = synthesize(&h, s);
    SyncAverage {
        shaft,
        teeth: a.teeth(shaft),
        averages: a.revs as f64 * a.pinion_per_shaft_order(shaft),
        angle_rad: (0..s).map(|i| TAU * i as f64 / s as f64).collect(),
        te_arcsec: te,
        harmonics: h
            .iter()
            .enumerate()
            .map(|(q, &v)| line(q as f64, v))
            .collect(),
        warnings: a.warnings.clone(),
    }
}

/// Average of the record's whole basic mesh periods (time-domain synchronous average over
/// basic periods; one basic period long, same start angle).
pub fn basic_period_average(rec: &TeRecord) -> Result<TeRecord, SignalError> {
    let a = analysed(rec)?;
    let bp = basic_period_revs(a.pinion_teeth, a.gear_teeth);
    let (len, count) = if a.periods >= 1 {
        (bp * a.samples_per_rev, a.periods)
    } else {
        (a.samples_per_rev, a.revs)
    };
    let mut avg = vec![0.0; len];
    for k in 0..count {
        for (v, x) in avg.iter_mut().zip(&a.te[k * len..(k + 1) * len]) {
            *v += x / count as f64;
        }
    }
    let mut out = rec.clone();
    out.pinion_angle_rad = rec.pinion_angle_rad[..len].to_vec();
    out.te_arcsec = avg;
    out.note = Some(format!(
        "synchronous average of {count} {}",
        if a.periods >= 1 {
            "basic mesh periods"
        } else {
            "pinion revolutions"
        }
    ));
    Ok(out)
}

/// Remove every component at or below `max_order` orders of `shaft` (zero-phase brick-wall
/// high-pass in the order domain; synchronous or not, DC included). Returns the analysed
/// whole periods.
pub fn remove_low_orders(
    rec: &TeRecord,
    shaft: Shaft,
    max_order: f64,
) -> Result<TeRecord, SignalError> {
    let a = analysed(rec)?;
    let cut = max_order * a.pinion_per_shaft_order(shaft);
    let n = a.te.len();
    let mut buf: Vec<Complex<f64>> = a.te.iter().map(|&v| Complex::new(v, 0.0)).collect();
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(n).process(&mut buf);
    for m in 0..=n / 2 {
        if (m as f64 / a.revs as f64) <= cut + 1e-9 {
            buf[m] = Complex::new(0.0, 0.0);
            if m > 0 {
                buf[n - m] = Complex::new(0.0, 0.0);
            }
        }
    }
    planner.plan_fft_inverse(n).process(&mut buf);
    let mut out = rec.clone();
    out.pinion_angle_rad = rec.pinion_angle_rad[..n].to_vec();
    out.te_arcsec = buf.iter().map(|c| c.re / n as f64).collect();
    Ok(out)
}

/// Amplitude and phase modulation of one tooth-mesh harmonic (McFadden 1986).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshDemod {
    pub shaft: Shaft,
    pub harmonic: u32,
    /// Orders kept on each side of the harmonic.
    pub half_band: u32,
    pub angle_rad: Vec<f64>,
    /// Envelope [arcsec]: one value per angle, the local amplitude of the harmonic.
    pub amplitude_arcsec: Vec<f64>,
    /// Phase modulation [rad], unwrapped, mean removed.
    pub phase_rad: Vec<f64>,
}

/// Demodulate mesh harmonic `harmonic` of the synchronous average `avg`: keep orders
/// k z +- B (B defaults to (z - 1) / 2 so neighbouring harmonics do not overlap), shift to
/// zero order and synthesize the complex envelope A(theta) e^{i phi(theta)}.
pub fn mesh_demodulation(
    avg: &SyncAverage,
    harmonic: u32,
    half_band: Option<u32>,
) -> Result<MeshDemod, SignalError> {
    let z = avg.teeth as usize;
    let b = half_band.unwrap_or(((z.max(2) - 1) / 2) as u32) as usize;
    let centre = harmonic as usize * z;
    if harmonic == 0 || centre + b >= avg.harmonics.len() || b >= centre {
        return Err(input_err(format!(
            "mesh harmonic {harmonic} +- {b} orders is outside the {} orders of the average",
            avg.harmonics.len().saturating_sub(1)
        )));
    }
    let coef: Vec<(i64, Complex<f64>)> = (centre - b..=centre + b)
        .map(|o| {
            let l = avg.harmonics[o];
            (
                o as i64 - centre as i64,
                Complex::from_polar(l.amplitude, l.phase),
            )
        })
        .collect();
    let mut amp = Vec::with_capacity(avg.angle_rad.len());
    let mut ph = Vec::with_capacity(avg.angle_rad.len());
    for &t in &avg.angle_rad {
        let mut c = Complex::new(0.0, 0.0);
        for &(d, v) in &coef {
            c += v * Complex::from_polar(1.0, d as f64 * t);
        }
        amp.push(c.norm());
        ph.push(c.arg());
    }
    unwrap_phase(&mut ph);
    let m = ph.iter().sum::<f64>() / ph.len().max(1) as f64;
    for p in &mut ph {
        *p -= m;
    }
    Ok(MeshDemod {
        shaft: avg.shaft,
        harmonic,
        half_band: b as u32,
        angle_rad: avg.angle_rad.clone(),
        amplitude_arcsec: amp,
        phase_rad: ph,
    })
}

/// How the noise floor was estimated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseMethod {
    /// From lines that are orders of neither shaft (needs at least two basic periods).
    NonSynchronous,
    /// Only one period: from shaft orders away from the mesh harmonics (+- 3 orders) and
    /// above order 5 (an upper bound: synchronous content is included).
    SynchronousCarpet,
}

/// Noise-floor estimate of a record's order spectrum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseFloor {
    /// Median line amplitude [arcsec].
    pub amplitude_arcsec: f64,
    /// The same in dB re 1 arcsec.
    pub db: f64,
    /// RMS [arcsec] of the lines used (their total power), a measure of the non-synchronous
    /// part of the record.
    pub rms_arcsec: f64,
    pub lines: usize,
    /// Highest pinion order considered.
    pub max_pinion_order: f64,
    pub method: NoiseMethod,
}

/// Noise floor up to `max_pinion_order` (default: 4 mesh harmonics, capped at Nyquist).
pub fn noise_floor(
    rec: &TeRecord,
    max_pinion_order: Option<f64>,
) -> Result<NoiseFloor, SignalError> {
    let a = analysed(rec)?;
    let c = coefficients(&a);
    Ok(noise_of(&a, &c, max_pinion_order))
}

/// [`noise_floor`] from already computed coefficients.
pub fn noise_of(a: &Analysed, c: &[Complex<f64>], max_pinion_order: Option<f64>) -> NoiseFloor {
    let nyq = (c.len() - 1) as f64 / a.revs as f64;
    let maxo = max_pinion_order
        .unwrap_or(4.0 * a.pinion_teeth as f64)
        .min(nyq);
    let mmax = ((maxo * a.revs as f64).floor() as usize).min(c.len() - 1);
    let mut amps: Vec<f64> = (1..=mmax)
        .filter(|&m| !a.is_shaft_bin(m, Shaft::Pinion) && !a.is_shaft_bin(m, Shaft::Gear))
        .map(|m| c[m].norm())
        .collect();
    let mut method = NoiseMethod::NonSynchronous;
    if amps.len() < 8 {
        method = NoiseMethod::SynchronousCarpet;
        let z = a.pinion_teeth as f64;
        amps = (1..=mmax)
            .filter(|&m| {
                let o = m as f64 / a.revs as f64;
                let near_mesh = ((o / z).round() >= 1.0) && (o - (o / z).round() * z).abs() <= 3.0;
                o > 5.0 && !near_mesh
            })
            .map(|m| c[m].norm())
            .collect();
    }
    let rms = (amps.iter().map(|v| v * v / 2.0).sum::<f64>()).sqrt();
    let mut sorted = amps.clone();
    sorted.sort_by(|x, y| x.total_cmp(y));
    let med = if sorted.is_empty() {
        0.0
    } else if sorted.len() % 2 == 1 {
        sorted[sorted.len() / 2]
    } else {
        0.5 * (sorted[sorted.len() / 2 - 1] + sorted[sorted.len() / 2])
    };
    NoiseFloor {
        amplitude_arcsec: med,
        db: db(med, 1.0),
        rms_arcsec: rms,
        lines: sorted.len(),
        max_pinion_order: maxo,
        method,
    }
}

/// What a spectral band is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BandKind {
    /// Order k of the pinion shaft.
    PinionOrder(u32),
    /// Order k of the gear shaft (not listed for 1:1, where it is the pinion order).
    GearOrder(u32),
    /// Tooth-mesh harmonic k (pinion order k z_p).
    Mesh(u32),
    /// Sideband `offset` orders of `shaft` from mesh harmonic `harmonic`.
    Sideband {
        harmonic: u32,
        shaft: Shaft,
        offset: i32,
    },
}

/// One spectral band (a single order line of the whole-period spectrum).
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    pub kind: BandKind,
    pub label: String,
    pub pinion_order: f64,
    pub amplitude_arcsec: f64,
    /// Phase [rad] referenced to angle 0 of the band's shaft.
    pub phase_rad: f64,
    pub db: f64,
}

/// Which bands to list.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandOptions {
    /// Shaft orders 1..=low_orders of each shaft.
    pub low_orders: u32,
    /// Mesh harmonics 1..=mesh_harmonics.
    pub mesh_harmonics: u32,
    /// Sidebands +-1..=sidebands shaft orders around each mesh harmonic.
    pub sidebands: u32,
    /// Upper pinion order of the noise-floor estimate (None: 4 mesh harmonics).
    pub noise_max_pinion_order: Option<f64>,
}

impl Default for BandOptions {
    fn default() -> Self {
        BandOptions {
            low_orders: 5,
            mesh_harmonics: 3,
            sidebands: 3,
            noise_max_pinion_order: None,
        }
    }
}

/// Spectral bands of a record plus its noise floor.
#[derive(Clone, Debug, PartialEq)]
pub struct BandTable {
    pub bands: Vec<Band>,
    pub noise: NoiseFloor,
    pub pinion_revs: usize,
    pub warnings: Vec<String>,
}

impl BandTable {
    pub fn find(&self, kind: BandKind) -> Option<&Band> {
        self.bands.iter().find(|b| b.kind == kind)
    }
}

/// The spectral bands of a record: low shaft orders of both shafts, mesh harmonics and their
/// sidebands at both shafts' order spacings, and the noise floor. At 1:1 the gear orders and
/// gear-spaced sidebands coincide with the pinion's and are listed once (as pinion).
pub fn spectral_bands(rec: &TeRecord, opts: &BandOptions) -> Result<BandTable, SignalError> {
    let a = analysed(rec)?;
    let c = coefficients(&a);
    let one_to_one = a.pinion_teeth == a.gear_teeth;
    let mut bands = Vec::new();
    let mut push = |kind: BandKind, label: String, pinion_order: f64| {
        let m = (pinion_order * a.revs as f64).round();
        if m < 1.0 || m as usize >= c.len() {
            return;
        }
        let v = c[m as usize];
        bands.push(Band {
            kind,
            label,
            pinion_order,
            amplitude_arcsec: v.norm(),
            phase_rad: v.arg(),
            db: db(v.norm(), 1.0),
        });
    };
    let pg = a.pinion_per_shaft_order(Shaft::Gear);
    for k in 1..=opts.low_orders {
        push(
            BandKind::PinionOrder(k),
            format!("pinion order {k}"),
            k as f64,
        );
    }
    if !one_to_one {
        for k in 1..=opts.low_orders {
            push(
                BandKind::GearOrder(k),
                format!("gear order {k}"),
                k as f64 * pg,
            );
        }
    }
    let zp = a.pinion_teeth as f64;
    for h in 1..=opts.mesh_harmonics {
        let centre = h as f64 * zp;
        push(BandKind::Mesh(h), format!("mesh harmonic {h}"), centre);
        for s in 1..=opts.sidebands as i32 {
            for sign in [-1, 1] {
                let off = sign * s;
                push(
                    BandKind::Sideband {
                        harmonic: h,
                        shaft: Shaft::Pinion,
                        offset: off,
                    },
                    format!("mesh {h} {off:+} pinion orders"),
                    centre + off as f64,
                );
                if !one_to_one {
                    push(
                        BandKind::Sideband {
                            harmonic: h,
                            shaft: Shaft::Gear,
                            offset: off,
                        },
                        format!("mesh {h} {off:+} gear orders"),
                        centre + off as f64 * pg,
                    );
                }
            }
        }
    }
    let noise = noise_of(&a, &c, opts.noise_max_pinion_order);
    Ok(BandTable {
        bands,
        noise,
        pinion_revs: a.revs,
        warnings: a.warnings,
    })
}
