//! Time integration of the 12-DOF model: Dormand-Prince 5(4) (adaptive, explicit) and Newmark
//! average acceleration (implicit trapezoidal rule, unconditionally stable, fixed step), with
//! the automatic transient criterion of `docs/DTE.md` 5.3.
//!
//! Physical coordinates (all 12 DOFs); the rigid-body mode is free and only drifts with the
//! net torque, which neither the mesh nor the TE sees. Output samples are taken at uniform
//! times, N per basic mesh period; each basic period is compared with the previous one,
//! `change_p = max_j |y_p,j - y_p-1,j| / (max y_p - min y_p)`, and the run is steady when
//! `change_p < tol`.

use super::effects::{SpeedFluctuation, TorqueFluctuation, TorqueSide};
use super::excitation::MeshExcitation;
use super::modal::Receptance;
use super::model::{Mat12, Model, Vec12, NDOF, TH4, TH6};
use super::ode::{Dopri5, OdeError, OdeStats, OdeSystem};
use crate::gear::geometry::Wheel;
use std::f64::consts::TAU;

/// Seeded phase noise for `speed_fluctuation`: dphi(t) = sum a_k / w_k sin(w_k t + psi_k),
/// 24 components at jittered log-spaced frequencies between 0.5 and 20 Hz, equal amplitudes
/// with sqrt(sum a_k^2 / 2) = rms.
#[derive(Clone, Debug)]
pub struct PhaseNoise {
    comps: Vec<(f64, f64, f64)>,
}

fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

impl PhaseNoise {
    pub fn new(s: &SpeedFluctuation) -> PhaseNoise {
        let k = 24;
        let a = s.rms_rad_per_s * (2.0 / k as f64).sqrt();
        let mut st = s.seed ^ 0x5DEE_CE66_D1CE_4E5B;
        let comps = (0..k)
            .map(|i| {
                let u = (i as f64 + splitmix(&mut st)) / k as f64;
                let f = 0.5 * (40.0f64).powf(u);
                (a, TAU * f, TAU * splitmix(&mut st))
            })
            .collect();
        PhaseNoise { comps }
    }
    /// dphi(t) [rad].
    pub fn phase(&self, t: f64) -> f64 {
        self.comps
            .iter()
            .map(|(a, w, p)| a / w * ((w * t + p).sin() - p.sin()))
            .sum()
    }
}

/// Everything that drives the model in time.
#[derive(Clone, Debug)]
pub struct Drive<'a> {
    pub model: &'a Model,
    pub exc: &'a MeshExcitation,
    /// Pinion speed [rad/s].
    pub omega_s: f64,
    /// Mesh load W0 [N].
    pub load_n: f64,
    pub torque_fluctuation: Option<TorqueFluctuation>,
    pub noise: Option<PhaseNoise>,
    pub contact_loss: bool,
}

impl Drive<'_> {
    /// Nominal pinion angle (plus speed-fluctuation phase) at time t.
    pub fn pinion_angle(&self, t: f64) -> f64 {
        self.exc.angle0_rad + self.omega_s * t + self.noise.as_ref().map_or(0.0, |n| n.phase(t))
    }
    /// (motor torque T1, load torque T2) [N m].
    pub fn torques(&self, t: f64) -> (f64, f64) {
        let t1 = self.load_n * self.model.r1;
        let t2 = self.load_n * self.model.r2;
        match self.torque_fluctuation {
            None => (t1, t2),
            Some(f) => {
                let shaft = match f.shaft {
                    Wheel::Pinion => self.omega_s * t,
                    Wheel::Gear => self.omega_s * t * self.model.r1 / self.model.r2,
                };
                let s = 1.0 + f.fraction * (f.order * shaft + f.phase_rad).cos();
                match f.side {
                    TorqueSide::Load => (t1, t2 * s),
                    TorqueSide::Motor => (t1 * s, t2),
                }
            }
        }
    }
    /// Mesh force for approach `d` and its rate `dd` at time t, with (k, y_s).
    pub fn mesh_force(&self, t: f64, d: f64, dd: f64) -> (f64, f64, f64) {
        let (k, ys) = self.exc.at(self.pinion_angle(t));
        let f = k * (d - ys) + self.load_n + self.model.c_mesh * dd;
        (if self.contact_loss { f.max(0.0) } else { f }, k, ys)
    }
    /// Static equilibrium at the mean load and mean static TE (start of a transient run).
    pub fn static_state(&self) -> Vec12 {
        let m = self.model;
        let ys_mean = self.exc.y_s_m.iter().sum::<f64>() / self.exc.len() as f64;
        let r0 = self.load_n - m.km_mean * ys_mean;
        let mut t = Vec12::zeros();
        t[TH4] = self.load_n * m.r1;
        t[TH6] = -self.load_n * m.r2;
        let b = t - m.g * r0;
        let mut rec = Receptance::new(m);
        rec.solve(0.0, &[b])[0].map(|c| c.re)
    }
}

struct Rhs<'a, 'b> {
    d: &'b Drive<'a>,
    /// Nonzeros of the structural stiffness and damping (see [`structural_nonzeros`]).
    nz: &'b [(usize, usize, f64, f64)],
}

/// Nonzeros `(i, j, k_ij, c_ij)` of the structural stiffness and damping, row by row: about
/// 30 of the 144 entries, so the explicit right-hand side (called 6 times per Dormand-Prince
/// step) costs a fifth of the dense products.
fn structural_nonzeros(m: &Model) -> Vec<(usize, usize, f64, f64)> {
    let mut v = Vec::new();
    for i in 0..NDOF {
        for j in 0..NDOF {
            let (k, c) = (m.k_struct[(i, j)], m.c_struct[(i, j)]);
            if k != 0.0 || c != 0.0 {
                v.push((i, j, k, c));
            }
        }
    }
    v
}

impl OdeSystem for Rhs<'_, '_> {
    fn dim(&self) -> usize {
        2 * NDOF
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let m = self.d.model;
        let (q, v) = x.split_at(NDOF);
        let (mut gq, mut gv) = (0.0, 0.0);
        for i in 0..NDOF {
            gq += m.g[i] * q[i];
            gv += m.g[i] * v[i];
        }
        let (f, _, _) = self.d.mesh_force(t, gq, gv);
        let (t1, t2) = self.d.torques(t);
        let mut r = [0.0f64; NDOF];
        for &(i, j, k, c) in self.nz {
            r[i] -= k * q[j] + c * v[j];
        }
        for (ri, gi) in r.iter_mut().zip(m.g.iter()) {
            *ri -= gi * f;
        }
        r[TH4] += t1;
        r[TH6] -= t2;
        dx[..NDOF].copy_from_slice(v);
        for i in 0..NDOF {
            dx[NDOF + i] = r[i] / m.mass[i];
        }
    }
}

/// Time integrator choice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Dormand-Prince 5(4), relative tolerance (absolute tolerances are derived from it:
    /// rtol times 1 um and 1 mm/s for translations, 1e-5 rad and 1e-2 rad/s for rotations).
    Dopri5 { rtol: f64 },
    /// Newmark average acceleration with `substeps` steps per output sample.
    Newmark { substeps: usize },
}

/// How long to integrate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Duration {
    /// Basic period by basic period until `change < tol`, at most `max_periods`.
    UntilSteady { tol: f64, max_periods: usize },
    /// A fixed simulated time [s] (thesis: 2 s); the whole basic periods at its end are kept.
    Fixed { seconds: f64 },
}

/// Output of a transient run.
#[derive(Clone, Debug)]
pub struct TransientResult {
    /// Output times [s] (uniform, N per basic period) over the kept periods.
    pub t_s: Vec<f64>,
    pub delta_m: Vec<f64>,
    pub te_m: Vec<f64>,
    pub force_n: Vec<f64>,
    /// Pinion angle at each output time [rad].
    pub pinion_angle_rad: Vec<f64>,
    /// Basic periods simulated in total and kept at the end.
    pub periods_simulated: usize,
    pub periods_kept: usize,
    /// Change between the last two basic periods (relative to TE peak-to-peak).
    pub last_change: f64,
    pub steady: bool,
    pub stats: OdeStats,
    /// Samples without contact (contact loss).
    pub contact_lost_fraction: f64,
}

/// Newmark average-acceleration stepper with the mesh as a rank-1 term (Sherman-Morrison on
/// the constant part, so one 12x12 inverse serves the whole run).
struct Newmark {
    h: f64,
    s0_inv: Mat12,
    u: Vec12,
    gu: f64,
}

impl Newmark {
    fn new(m: &Model, h: f64) -> Result<Newmark, OdeError> {
        let mut s0 = m.k_struct + m.c_struct * (2.0 / h);
        for i in 0..NDOF {
            s0[(i, i)] += 4.0 / (h * h) * m.mass[i];
        }
        let s0_inv = s0.try_inverse().ok_or_else(|| OdeError {
            t: 0.0,
            reason: "Newmark effective matrix is singular".into(),
        })?;
        let u = s0_inv * m.g;
        Ok(Newmark {
            h,
            s0_inv,
            u,
            gu: m.g.dot(&u),
        })
    }

    /// One step from t to t + h; (q, v, a) updated in place.
    fn step(&self, d: &Drive, t: f64, q: &mut Vec12, v: &mut Vec12, a: &mut Vec12) {
        let m = d.model;
        let h = self.h;
        let t1 = t + h;
        let (k, ys) = d.exc.at(d.pinion_angle(t1));
        let (tq1, tq2) = d.torques(t1);
        let mut rhs = m
            .mass
            .component_mul(&(*q * (4.0 / (h * h)) + *v * (4.0 / h) + *a))
            + m.c_struct * (*q * (2.0 / h) + *v);
        rhs[TH4] += tq1;
        rhs[TH6] -= tq2;
        let gq = m.g.dot(q);
        let gv = m.g.dot(v);
        // Mesh force F = kappa g.q_new - f0 with kappa = k + 2 c_m / h when in contact.
        let kappa = k + 2.0 * m.c_mesh / h;
        let f0 = k * ys - d.load_n + m.c_mesh * (2.0 / h * gq + gv);
        let solve = |kap: f64, extra: f64| -> Vec12 {
            let b = rhs + m.g * extra;
            let sb = self.s0_inv * b;
            sb - self.u * (kap * m.g.dot(&sb) / (1.0 + kap * self.gu))
        };
        let mut qn = solve(kappa, f0);
        if d.contact_loss && kappa * m.g.dot(&qn) - f0 < 0.0 {
            // Separated: no mesh force this step.
            qn = solve(0.0, 0.0);
        }
        let vn = (qn - *q) * (2.0 / h) - *v;
        let an = (qn - *q) * (4.0 / (h * h)) - *v * (4.0 / h) - *a;
        *q = qn;
        *v = vn;
        *a = an;
    }
}

fn acceleration(d: &Drive, t: f64, q: &Vec12, v: &Vec12) -> Vec12 {
    let m = d.model;
    let (f, _, _) = d.mesh_force(t, m.g.dot(q), m.g.dot(v));
    let (t1, t2) = d.torques(t);
    let mut r = -(m.k_struct * q) - m.c_struct * v - m.g * f;
    r[TH4] += t1;
    r[TH6] -= t2;
    r.component_div(&m.mass)
}

/// Integrate from the static state (or `start`, [q; v]) and keep the final whole basic
/// periods. `n` output samples per basic period of `period_s` seconds.
pub fn integrate(
    d: &Drive,
    integrator: Integrator,
    duration: Duration,
    n: usize,
    period_s: f64,
    keep_periods: usize,
    start: Option<(Vec12, Vec12)>,
) -> Result<TransientResult, OdeError> {
    let m = d.model;
    let dt = period_s / n as f64;
    let (mut q, mut v) = start.unwrap_or_else(|| (d.static_state(), Vec12::zeros()));
    let mut t = 0.0;
    let (max_periods, tol) = match duration {
        Duration::UntilSteady { tol, max_periods } => (max_periods.max(2), tol),
        Duration::Fixed { seconds } => (((seconds / period_s).floor() as usize).max(1), -1.0),
    };
    let keep = keep_periods.max(1).min(max_periods);
    let mut hist: Vec<[Vec<f64>; 5]> = Vec::new();
    let mut stats = OdeStats::default();
    let mut last_change = f64::INFINITY;
    let mut steady = false;
    let mut periods = 0;
    // Integrator state.
    let mut x = vec![0.0; 2 * NDOF];
    x[..NDOF].copy_from_slice(q.as_slice());
    x[NDOF..].copy_from_slice(v.as_slice());
    let mut dp = match integrator {
        Integrator::Dopri5 { rtol } => {
            let mut atol = vec![0.0; 2 * NDOF];
            for i in 0..NDOF {
                let (a, b) = if i < 6 { (1e-6, 1e-3) } else { (1e-5, 1e-2) };
                atol[i] = rtol * a;
                atol[NDOF + i] = rtol * b;
            }
            Some(Dopri5::new(2 * NDOF, rtol, atol, dt / 4.0, dt))
        }
        Integrator::Newmark { .. } => None,
    };
    let (nm, sub) = match integrator {
        Integrator::Newmark { substeps } => {
            let s = substeps.max(1);
            (Some(Newmark::new(m, dt / s as f64)?), s)
        }
        Integrator::Dopri5 { .. } => (None, 1),
    };
    let nz = structural_nonzeros(m);
    let mut a = acceleration(d, t, &q, &v);
    while periods < max_periods {
        let mut rec: [Vec<f64>; 5] = Default::default();
        for j in 0..n {
            // Sample at the start of each interval, so period p holds t = p T + j dt.
            let (dl, ddl) = (m.g.dot(&q), m.g.dot(&v));
            let (f, _, _) = d.mesh_force(t, dl, ddl);
            rec[0].push(t);
            rec[1].push(dl);
            rec[2].push(m.gy.dot(&q));
            rec[3].push(f);
            rec[4].push(d.pinion_angle(t));
            let t_end = (periods * n + j + 1) as f64 * dt;
            if let Some(s) = dp.as_mut() {
                let mut sys = Rhs { d, nz: &nz };
                s.advance(&mut sys, &mut t, &mut x, t_end)?;
                q = Vec12::from_column_slice(&x[..NDOF]);
                v = Vec12::from_column_slice(&x[NDOF..]);
            } else if let Some(nmk) = nm.as_ref() {
                for _ in 0..sub {
                    nmk.step(d, t, &mut q, &mut v, &mut a);
                    t += nmk.h;
                }
                t = t_end;
                if !q.iter().all(|x| x.is_finite()) {
                    return Err(OdeError {
                        t,
                        reason: "non-finite state".into(),
                    });
                }
            }
        }
        periods += 1;
        if let Some(prev) = hist.last() {
            let y = &rec[2];
            let (lo, hi) = y
                .iter()
                .fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
            let diff = y
                .iter()
                .zip(&prev[2])
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            last_change = diff / (hi - lo).max(1e-30);
            if tol > 0.0 && last_change < tol {
                steady = true;
            }
        }
        hist.push(rec);
        if hist.len() > keep + 1 {
            hist.remove(0);
        }
        if steady {
            break;
        }
    }
    if let Some(s) = dp {
        stats = s.stats;
    } else {
        stats.accepted = periods * n * sub;
        stats.rhs_evals = stats.accepted;
    }
    let kept = &hist[hist.len() - keep..];
    let cat = |k: usize| {
        kept.iter()
            .flat_map(|r| r[k].iter().copied())
            .collect::<Vec<f64>>()
    };
    let force = cat(3);
    let lost = if d.contact_loss {
        force.iter().filter(|f| **f <= 0.0).count() as f64 / force.len().max(1) as f64
    } else {
        0.0
    };
    Ok(TransientResult {
        t_s: cat(0),
        delta_m: cat(1),
        te_m: cat(2),
        force_n: force,
        pinion_angle_rad: cat(4),
        periods_simulated: periods,
        periods_kept: keep,
        last_change,
        steady: steady || tol < 0.0,
        stats,
        contact_lost_fraction: lost,
    })
}

/// Total mechanical energy (kinetic + strain at mesh stiffness `km`) of a state.
pub fn energy(m: &Model, q: &Vec12, v: &Vec12, km: f64) -> f64 {
    m.kinetic_energy(v) + m.strain_energy(q, km)
}

/// Integrate from (q0, v0) over `steps` output intervals of `dt` and call `visit(t, q, v)` at
/// the start and after every interval (energy balances, custom outputs).
pub fn trace(
    d: &Drive,
    integrator: Integrator,
    start: (Vec12, Vec12),
    dt: f64,
    steps: usize,
    visit: &mut dyn FnMut(f64, &Vec12, &Vec12),
) -> Result<OdeStats, OdeError> {
    let m = d.model;
    let (mut q, mut v) = start;
    let mut t = 0.0;
    visit(t, &q, &v);
    match integrator {
        Integrator::Dopri5 { rtol } => {
            let mut atol = vec![0.0; 2 * NDOF];
            for i in 0..NDOF {
                let (a, b) = if i < 6 { (1e-6, 1e-3) } else { (1e-5, 1e-2) };
                atol[i] = rtol * a;
                atol[NDOF + i] = rtol * b;
            }
            let mut s = Dopri5::new(2 * NDOF, rtol, atol, dt / 4.0, dt);
            let nz = structural_nonzeros(m);
            let mut x = vec![0.0; 2 * NDOF];
            x[..NDOF].copy_from_slice(q.as_slice());
            x[NDOF..].copy_from_slice(v.as_slice());
            for k in 1..=steps {
                let mut sys = Rhs { d, nz: &nz };
                s.advance(&mut sys, &mut t, &mut x, k as f64 * dt)?;
                q = Vec12::from_column_slice(&x[..NDOF]);
                v = Vec12::from_column_slice(&x[NDOF..]);
                visit(t, &q, &v);
            }
            Ok(s.stats)
        }
        Integrator::Newmark { substeps } => {
            let sub = substeps.max(1);
            let nm = Newmark::new(m, dt / sub as f64)?;
            let mut a = acceleration(d, t, &q, &v);
            for k in 1..=steps {
                for _ in 0..sub {
                    nm.step(d, t, &mut q, &mut v, &mut a);
                    t += nm.h;
                }
                t = k as f64 * dt;
                visit(t, &q, &v);
            }
            Ok(OdeStats {
                accepted: steps * sub,
                rejected: 0,
                rhs_evals: steps * sub,
            })
        }
    }
}
