//! The mesh excitation: loaded static TE y_s and mesh stiffness k_m as periodic tables over one
//! basic mesh period of pinion angle.
//!
//! Sign: y_s is the static mesh approach along the line of action [m], positive when the
//! teeth are compressed (the gear lags), i.e. `y_s = -TE_te-record * r_b1` with the te-record/1
//! TE in radians. The table belongs to a mesh load W (`load_n`); with a linear compliance
//! `y_s = e + W / k` (Ozguven & Houser eq. 7.14) it is moved to another load or stiffness scale
//! by [`MeshExcitation::at_load`] and [`MeshExcitation::with_stiffness_scale`].

use crate::formats::te_record::{TeRecord, ARCSEC_PER_RAD};
use std::f64::consts::TAU;

/// A bad excitation source.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ExcitationError(pub String);

/// y_s and k_m sampled uniformly over one basic mesh period.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshExcitation {
    pub pinion_teeth: u32,
    pub gear_teeth: u32,
    /// Pinion revolutions in the table (one basic mesh period).
    pub revs: u32,
    /// Pinion angle of sample 0 [rad]; sample j is at `angle0_rad + j * step`.
    pub angle0_rad: f64,
    /// Mesh stiffness [N/m] per sample.
    pub k_m_n_per_m: Vec<f64>,
    /// Loaded static TE along the line of action [m] per sample.
    pub y_s_m: Vec<f64>,
    /// Mesh load W the table was computed at [N].
    pub load_n: f64,
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Basic mesh period in pinion revolutions.
pub fn basic_period_revs(z1: u32, z2: u32) -> u32 {
    z2 / gcd(z1, z2).max(1)
}

impl MeshExcitation {
    /// Samples per basic period.
    pub fn len(&self) -> usize {
        self.y_s_m.len()
    }
    pub fn is_empty(&self) -> bool {
        self.y_s_m.is_empty()
    }
    /// Angle step [rad].
    pub fn step_rad(&self) -> f64 {
        TAU * self.revs as f64 / self.len().max(1) as f64
    }
    /// Samples per mesh cycle (may be fractional for resampled records).
    pub fn samples_per_mesh(&self) -> f64 {
        self.len() as f64 / (self.pinion_teeth as f64 * self.revs as f64)
    }
    /// Mean mesh stiffness of the table [N/m].
    pub fn mean_stiffness(&self) -> f64 {
        self.k_m_n_per_m.iter().sum::<f64>() / self.len().max(1) as f64
    }

    /// (k_m, y_s) at any pinion angle: periodic linear interpolation of the table.
    pub fn at(&self, pinion_angle_rad: f64) -> (f64, f64) {
        let n = self.len();
        let u = (pinion_angle_rad - self.angle0_rad) / self.step_rad();
        let u = u.rem_euclid(n as f64);
        let i = (u.floor() as usize).min(n - 1);
        let f = u - i as f64;
        let j = (i + 1) % n;
        (
            self.k_m_n_per_m[i] + f * (self.k_m_n_per_m[j] - self.k_m_n_per_m[i]),
            self.y_s_m[i] + f * (self.y_s_m[j] - self.y_s_m[i]),
        )
    }

    /// Analytic stand-in: a rectangular single/double-contact stiffness wave and
    /// `y_s = W / k(phi) + mesh_error_m cos(z1 phi)`. Each mesh cycle starts with double
    /// contact, which lasts `contact_ratio - 1` of the cycle; `k_single = rho k_double`, and
    /// k_double is set so that the sampled mean equals `k_mean`.
    #[allow(clippy::too_many_arguments)]
    pub fn rectangular(
        pinion_teeth: u32,
        gear_teeth: u32,
        contact_ratio: f64,
        single_to_double_stiffness: f64,
        k_mean: f64,
        load_n: f64,
        mesh_error_m: f64,
        samples_per_mesh: usize,
    ) -> MeshExcitation {
        let revs = basic_period_revs(pinion_teeth, gear_teeth);
        let spm = samples_per_mesh.max(2);
        let n_double = (0..spm)
            .filter(|&j| (j as f64) < (contact_ratio - 1.0) * spm as f64)
            .count();
        let rho = single_to_double_stiffness;
        let k_double = k_mean * spm as f64 / (n_double as f64 + rho * (spm - n_double) as f64);
        let n = spm * pinion_teeth as usize * revs as usize;
        let step = TAU * revs as f64 / n as f64;
        let mut k = Vec::with_capacity(n);
        let mut y = Vec::with_capacity(n);
        for i in 0..n {
            let kk = if i % spm < n_double {
                k_double
            } else {
                rho * k_double
            };
            let phi = i as f64 * step;
            k.push(kk);
            y.push(load_n / kk + mesh_error_m * (pinion_teeth as f64 * phi).cos());
        }
        MeshExcitation {
            pinion_teeth,
            gear_teeth,
            revs,
            angle0_rad: 0.0,
            k_m_n_per_m: k,
            y_s_m: y,
            load_n,
        }
    }

    /// Constant stiffness and a given y_s table (tests and closed forms).
    pub fn from_table(
        pinion_teeth: u32,
        gear_teeth: u32,
        k_m: f64,
        y_s_m: Vec<f64>,
        load_n: f64,
    ) -> MeshExcitation {
        let n = y_s_m.len();
        MeshExcitation {
            pinion_teeth,
            gear_teeth,
            revs: basic_period_revs(pinion_teeth, gear_teeth),
            angle0_rad: 0.0,
            k_m_n_per_m: vec![k_m; n],
            y_s_m,
            load_n,
        }
    }

    /// From a static (slow-roll) te-record/1 with a constant mean stiffness (thesis 7.2.2:
    /// "if measured static TE is used ... the average value of the tooth-mesh stiffness").
    /// The record's mean carries no information, so y_s = W / k_mean + (demeaned TE). The
    /// first whole basic period is used.
    pub fn from_te_record(
        rec: &TeRecord,
        pinion_base_radius_m: f64,
        k_mean: f64,
        load_n: f64,
    ) -> Result<MeshExcitation, ExcitationError> {
        let revs = rec.basic_period_pinion_revs();
        if rec.whole_basic_periods() < 1 {
            return Err(ExcitationError(format!(
                "the static TE record covers less than one basic mesh period ({revs} pinion rev)"
            )));
        }
        let spr = rec.samples_per_rev();
        let n = (spr * revs as f64).round() as usize;
        if n < 8 || n > rec.te_arcsec.len() {
            return Err(ExcitationError(format!(
                "cannot take {n} samples of one basic period from a record of {} samples",
                rec.te_arcsec.len()
            )));
        }
        let te = &rec.te_arcsec[..n];
        let mean = te.iter().sum::<f64>() / n as f64;
        let y: Vec<f64> = te
            .iter()
            .map(|t| load_n / k_mean - (t - mean) / ARCSEC_PER_RAD * pinion_base_radius_m)
            .collect();
        Ok(MeshExcitation {
            pinion_teeth: rec.pinion_teeth,
            gear_teeth: rec.gear_teeth,
            revs,
            angle0_rad: rec.pinion_angle_rad[0],
            k_m_n_per_m: vec![k_mean; n],
            y_s_m: y,
            load_n,
        })
    }

    /// From the loaded static TE solver's tables (`gear::ste::SteResult::excitation`): the
    /// tangent mesh stiffness k_m(theta) and the loaded static TE y_s(theta) = delta over its
    /// basic period, at the solver's mesh load (thesis 7.2.2, Ozguven & Houser 1988).
    pub fn from_static(
        e: &crate::gear::ste::MeshExcitation,
        pinion_teeth: u32,
        gear_teeth: u32,
    ) -> Result<MeshExcitation, ExcitationError> {
        let n = e.y_s_m.len();
        let revs = basic_period_revs(pinion_teeth, gear_teeth);
        if n < 8 || e.k_m_n_per_m.len() != n || e.pinion_revs != revs as u64 {
            return Err(ExcitationError(format!(
                "static TE tables: {n} samples over {} pinion revs, expected >= 8 samples over \
                 the {pinion_teeth}:{gear_teeth} basic period of {revs} revs",
                e.pinion_revs
            )));
        }
        if !e.k_m_n_per_m.iter().all(|k| k.is_finite() && *k > 0.0) {
            return Err(ExcitationError(
                "static TE tables: mesh stiffness must be finite and > 0 everywhere".into(),
            ));
        }
        Ok(MeshExcitation {
            pinion_teeth,
            gear_teeth,
            revs,
            angle0_rad: e.pinion_angle_rad.first().copied().unwrap_or(0.0),
            k_m_n_per_m: e.k_m_n_per_m.clone(),
            y_s_m: e.y_s_m.clone(),
            load_n: e.w0_n,
        })
    }

    /// The same mesh at another load: y_s' = y_s + (W' - W) / k (linear compliance).
    pub fn at_load(&self, load_n: f64) -> MeshExcitation {
        let mut e = self.clone();
        for (y, k) in e.y_s_m.iter_mut().zip(&self.k_m_n_per_m) {
            *y += (load_n - self.load_n) / k;
        }
        e.load_n = load_n;
        e
    }

    /// Stiffness scaled by `s`: k' = s k, y_s' = y_s - W / k + W / (s k).
    pub fn with_stiffness_scale(&self, s: f64) -> MeshExcitation {
        let mut e = self.clone();
        for (y, k) in e.y_s_m.iter_mut().zip(e.k_m_n_per_m.iter_mut()) {
            *y += self.load_n / (s * *k) - self.load_n / *k;
            *k *= s;
        }
        e
    }

    /// Resampled to `n` samples per basic period (periodic linear interpolation), starting at
    /// the same angle.
    pub fn resampled(&self, n: usize) -> MeshExcitation {
        if n == self.len() {
            return self.clone();
        }
        let step = TAU * self.revs as f64 / n as f64;
        let (k, y): (Vec<f64>, Vec<f64>) = (0..n)
            .map(|i| self.at(self.angle0_rad + i as f64 * step))
            .unzip();
        MeshExcitation {
            k_m_n_per_m: k,
            y_s_m: y,
            ..self.clone()
        }
    }

    /// Static TE in te-record/1 units (arcsec, negative under load) on the table grid.
    pub fn static_te_arcsec(&self, pinion_base_radius_m: f64) -> Vec<f64> {
        self.y_s_m
            .iter()
            .map(|y| -y / pinion_base_radius_m * ARCSEC_PER_RAD)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangular_wave_has_the_requested_mean_and_elastic_static_te() {
        let e = MeshExcitation::rectangular(32, 32, 1.668, 0.6, 3e8, 1000.0, 0.0, 64);
        assert_eq!(e.len(), 2048);
        assert!((e.mean_stiffness() - 3e8).abs() < 1e-3);
        let kmax = e.k_m_n_per_m.iter().cloned().fold(0.0, f64::max);
        let kmin = e.k_m_n_per_m.iter().cloned().fold(f64::MAX, f64::min);
        assert!((kmin / kmax - 0.6).abs() < 1e-12);
        // Double contact on 43 of 64 samples (0.668 * 64 = 42.75).
        assert_eq!(
            e.k_m_n_per_m
                .iter()
                .take(64)
                .filter(|&&k| k == kmax)
                .count(),
            43
        );
        // y_s = W / k; moving the load or the stiffness keeps that form.
        let e2 = e.at_load(2000.0).with_stiffness_scale(0.5);
        for i in [0, 50, 2047] {
            let want = 2000.0 / (0.5 * e.k_m_n_per_m[i]);
            assert!((e2.y_s_m[i] - want).abs() < 1e-18, "{i}");
        }
        let (k, y) = e.at(e.step_rad() * 10.5);
        assert_eq!(k, kmax);
        assert!((y - 1000.0 / kmax).abs() < 1e-18);
    }
}
