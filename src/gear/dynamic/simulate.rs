//! One operating point: parameter set + mesh excitation + (speed, torque, effects) -> dynamic
//! TE over whole basic mesh periods, mesh force, dynamic factor.
//!
//! [`Simulator::run`] is the cheap library call for diagnosis: with the default periodic
//! solver a steady state of the thesis steel set at 2048 samples per basic period takes a few
//! milliseconds (bench numbers in `docs/DTE.md` 7).

use super::effects::DynEffects;
use super::excitation::{ExcitationError, MeshExcitation};
use super::model::Model;
use super::params::{DynParams, ExcitationSpec};
use super::periodic::{self, PeriodicError, PeriodicProblem, Transfers};
use super::transient::{self, Drive, Duration, Integrator, PhaseNoise};
use crate::dsp::{self, Line};
use crate::formats::te_record::{Source, TeRecord, ARCSEC_PER_RAD};
use crate::limits;
use std::f64::consts::TAU;

/// Steady-state method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Direct periodic solution (harmonic balance / AFT, GMRES; Newton for contact loss).
    Periodic,
    /// Time integration.
    Transient(Integrator),
}

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    pub method: Method,
    /// For time integration.
    pub duration: Duration,
    /// Output grid (and periodic-solver grid) in samples per mesh cycle; `None` keeps the
    /// excitation table's own grid.
    pub samples_per_mesh: Option<usize>,
    /// Relative tolerance of the periodic equations.
    pub periodic_tol: f64,
    /// Basic periods in the output record.
    pub keep_periods: usize,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            method: Method::Periodic,
            duration: Duration::UntilSteady {
                tol: 1e-4,
                max_periods: 400,
            },
            samples_per_mesh: None,
            periodic_tol: 1e-10,
            keep_periods: 1,
        }
    }
}

/// Operating conditions of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Conditions {
    pub speed_hz: f64,
    pub pinion_torque_nm: f64,
    pub effects: DynEffects,
}

/// Why a run failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Excitation(#[from] ExcitationError),
    #[error(transparent)]
    Periodic(#[from] PeriodicError),
    #[error(transparent)]
    Ode(#[from] super::ode::OdeError),
    #[error("{0}")]
    Input(String),
}

/// Solver diagnostics of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunInfo {
    pub method: String,
    pub periods_simulated: usize,
    /// Change between the last two basic periods (time integration).
    pub last_change: f64,
    pub steady: bool,
    pub gmres_iterations: usize,
    pub newton_iterations: usize,
    pub rhs_evals: usize,
    pub contact_lost_fraction: f64,
}

/// Result of one run, on a uniform pinion-angle grid covering whole basic periods.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub speed_hz: f64,
    pub pinion_torque_nm: f64,
    pub pinion_teeth: u32,
    pub gear_teeth: u32,
    pub pinion_base_radius_m: f64,
    /// Pinion revolutions covered.
    pub revs: u32,
    pub pinion_angle_rad: Vec<f64>,
    /// Dynamic TE y = r1 th1 - r2 th2 along the line of action [m] (positive = gear lags).
    pub te_m: Vec<f64>,
    /// Loaded static TE y_s on the same grid [m].
    pub static_te_m: Vec<f64>,
    /// Mesh force [N].
    pub force_n: Vec<f64>,
    /// Mean mesh load W0 [N].
    pub load_n: f64,
    pub info: RunInfo,
}

impl RunResult {
    /// Dynamic TE in te-record/1 units: arcsec on the pinion, negative when the gear lags.
    pub fn te_arcsec(&self) -> Vec<f64> {
        self.te_m
            .iter()
            .map(|y| -y / self.pinion_base_radius_m * ARCSEC_PER_RAD)
            .collect()
    }
    /// Static TE in te-record/1 units.
    pub fn static_te_arcsec(&self) -> Vec<f64> {
        self.static_te_m
            .iter()
            .map(|y| -y / self.pinion_base_radius_m * ARCSEC_PER_RAD)
            .collect()
    }
    /// Amplitude [arcsec] and phase of the k-th tooth-mesh harmonic (pinion order k z1).
    pub fn mesh_harmonic(&self, k: u32) -> Line {
        dsp::order_component(
            &self.te_arcsec(),
            self.revs as f64,
            (k * self.pinion_teeth) as f64,
        )
    }
    /// The same for the static TE.
    pub fn static_mesh_harmonic(&self, k: u32) -> Line {
        dsp::order_component(
            &self.static_te_arcsec(),
            self.revs as f64,
            (k * self.pinion_teeth) as f64,
        )
    }
    /// Dynamic factor K_v = max F_mesh / W0 (Ozguven & Houser).
    pub fn dynamic_factor(&self) -> f64 {
        let fmax = self.force_n.iter().cloned().fold(f64::MIN, f64::max);
        fmax / self.load_n.max(1e-300)
    }
    /// The dynamic TE as a te-record/1 (source = simulated).
    pub fn to_te_record(&self, note: &str) -> TeRecord {
        TeRecord {
            pinion_teeth: self.pinion_teeth,
            gear_teeth: self.gear_teeth,
            pinion_speed_hz: self.speed_hz,
            pinion_torque_nm: self.pinion_torque_nm,
            source: Some(Source::Simulated),
            encoders: None,
            note: Some(note.to_string()),
            extra: vec![("method".into(), self.info.method.clone())],
            pinion_angle_rad: self.pinion_angle_rad.clone(),
            te_arcsec: self.te_arcsec(),
        }
    }
}

/// Build the deck's mesh excitation at its operating torque.
pub fn excitation_for(p: &DynParams) -> Result<MeshExcitation, SimError> {
    let w = p.mesh_load_n(p.pinion_torque_nm);
    match &p.excitation {
        ExcitationSpec::Rectangular {
            contact_ratio,
            single_to_double_stiffness,
            mesh_error_m,
            samples_per_mesh,
        } => Ok(MeshExcitation::rectangular(
            p.pinion_teeth,
            p.gear_teeth,
            *contact_ratio,
            *single_to_double_stiffness,
            p.mesh_stiffness_n_per_m,
            w,
            *mesh_error_m,
            *samples_per_mesh,
        )),
        ExcitationSpec::TeRecord { path } => {
            let (rec, _warnings) = TeRecord::read(path)
                .map_err(|e| SimError::Input(format!("excitation record: {e}")))?;
            if rec.pinion_teeth != p.pinion_teeth || rec.gear_teeth != p.gear_teeth {
                return Err(SimError::Input(format!(
                    "{}: record is {}:{}, the parameter set {}:{}",
                    path.display(),
                    rec.pinion_teeth,
                    rec.gear_teeth,
                    p.pinion_teeth,
                    p.gear_teeth
                )));
            }
            let w_rec = p.mesh_load_n(rec.pinion_torque_nm);
            let e = MeshExcitation::from_te_record(
                &rec,
                p.pinion_base_radius_m,
                p.mesh_stiffness_n_per_m,
                w_rec,
            )?;
            Ok(e.at_load(w))
        }
        ExcitationSpec::Rig { .. } => excitation_for_torque(p, p.pinion_torque_nm),
    }
}

/// The deck's mesh excitation computed at `pinion_torque_nm`. For a rig-file source the static
/// TE solver (`gear::ste`, the rig's errors and solver settings) is run at that torque, so the
/// tables carry the load dependence of k_m and y_s exactly; the other sources are linear in load
/// and are moved with [`MeshExcitation::at_load`].
pub fn excitation_for_torque(
    p: &DynParams,
    pinion_torque_nm: f64,
) -> Result<MeshExcitation, SimError> {
    let ExcitationSpec::Rig { path } = &p.excitation else {
        let mut q = p.clone();
        q.pinion_torque_nm = pinion_torque_nm;
        return excitation_for(&q);
    };
    let bad = |e: &dyn std::fmt::Display| SimError::Input(format!("excitation rig: {e}"));
    let rig = crate::gear::Rig::load(path).map_err(|e| bad(&e))?;
    let g = &rig.geometry;
    if g.pinion.teeth != p.pinion_teeth || g.gear.teeth != p.gear_teeth {
        return Err(SimError::Input(format!(
            "{}: rig is {}:{}, the parameter set {}:{}",
            path.display(),
            g.pinion.teeth,
            g.gear.teeth,
            p.pinion_teeth,
            p.gear_teeth
        )));
    }
    let model = crate::gear::ste::SteModel::new(&rig, &crate::gear::ste::SteOptions::default())
        .map_err(|e| bad(&e))?;
    // The dynamic deck's r1 defines W0 = T / r1: solve the static TE at that mesh load (the
    // rig's r_b1 may differ slightly from the deck's rounded r1).
    let w0 = p.mesh_load_n(pinion_torque_nm);
    let r = model
        .evaluate(
            w0 * g.pinion.base_radius_m,
            &rig.all_effects(),
            &crate::gear::ste::EvalOptions::fast(),
        )
        .map_err(|e| bad(&e))?;
    Ok(MeshExcitation::from_static(
        &r.excitation(),
        p.pinion_teeth,
        p.gear_teeth,
    )?)
}

/// A parameter set with its excitation, ready to run many operating points.
#[derive(Clone, Debug)]
pub struct Simulator {
    pub params: DynParams,
    /// Excitation at the mesh load it was computed for (`load_n`).
    pub excitation: MeshExcitation,
    pub settings: SolverSettings,
}

impl Simulator {
    pub fn new(params: DynParams, excitation: MeshExcitation, settings: SolverSettings) -> Self {
        Simulator {
            params,
            excitation,
            settings,
        }
    }

    /// The model used for runs with these effects: mean stiffness = mean of the (scaled)
    /// excitation table.
    pub fn model(&self, fx: &DynEffects) -> Model {
        let km = self.excitation.mean_stiffness() * fx.mesh_stiffness_scale;
        Model::with_mean_stiffness(&self.params, fx, km)
    }

    /// Samples per basic period of each run, checked against `limits::MAX_DTE_SAMPLES` (the
    /// `samples_per_mesh` setting, `--samples-per-mesh`, or the excitation's own grid).
    pub fn samples_per_run(&self) -> Result<usize, String> {
        let e = &self.excitation;
        match self.settings.samples_per_mesh {
            Some(spm) => {
                if !(8..=limits::MAX_SAMPLES_PER_MESH).contains(&spm) {
                    return Err(format!(
                        "samples per mesh (--samples-per-mesh) {spm}: expected 8..={}",
                        limits::MAX_SAMPLES_PER_MESH
                    ));
                }
                let n = limits::basic_period_samples(spm, e.pinion_teeth, e.gear_teeth);
                limits::check_dte_samples(n)
                    .map_err(|m| format!("samples per mesh (--samples-per-mesh) {spm}: {m}"))
            }
            None => limits::check_dte_samples(e.len() as u128),
        }
    }

    /// One steady-state run.
    pub fn run(&self, c: &Conditions) -> Result<RunResult, SimError> {
        let r = self.run_unchecked(c)?;
        // A result is only returned when every sample is a number (issue 21).
        let bad = r
            .te_m
            .iter()
            .chain(&r.force_n)
            .chain(&r.static_te_m)
            .any(|v| !v.is_finite());
        if bad {
            return Err(SimError::Input(format!(
                "speed {} Hz, torque {} N m: the dynamic TE is not finite (parameters far outside \
                 a gear pair's range?)",
                c.speed_hz, c.pinion_torque_nm
            )));
        }
        Ok(r)
    }

    fn run_unchecked(&self, c: &Conditions) -> Result<RunResult, SimError> {
        let p = &self.params;
        limits::RUN_SPEED_HZ
            .check(c.speed_hz)
            .map_err(|m| SimError::Input(format!("speed: {m}")))?;
        limits::DRIVING_TORQUE_NM
            .check(c.pinion_torque_nm)
            .map_err(|m| SimError::Input(format!("torque: {m}")))?;
        self.samples_per_run().map_err(SimError::Input)?;
        let fx = &c.effects;
        let w0 = p.mesh_load_n(c.pinion_torque_nm);
        let mut exc = self
            .excitation
            .with_stiffness_scale(fx.mesh_stiffness_scale);
        exc = exc.at_load(w0);
        if let Some(spm) = self.settings.samples_per_mesh {
            // Bounded by samples_per_run above.
            let n = spm * exc.pinion_teeth as usize * exc.revs as usize;
            exc = exc.resampled(n);
        }
        let model = Model::with_mean_stiffness(p, fx, exc.mean_stiffness());
        let n = exc.len();
        let revs = exc.revs;
        let period = revs as f64 / c.speed_hz;
        let step = exc.step_rad();
        let method = if fx.is_periodic(revs, p.pinion_teeth, p.gear_teeth) {
            self.settings.method
        } else {
            // Speed fluctuation (or a torque order not periodic over the basic period):
            // integrate in time.
            match self.settings.method {
                Method::Periodic => Method::Transient(Integrator::Newmark { substeps: 1 }),
                m => m,
            }
        };
        let keep = self.settings.keep_periods.max(1);
        match method {
            Method::Periodic => {
                let transfers = Transfers::new(&model, n, period);
                let times: Vec<f64> = (0..n).map(|j| j as f64 * period / n as f64).collect();
                let drive = Drive {
                    model: &model,
                    exc: &exc,
                    omega_s: TAU * c.speed_hz,
                    load_n: w0,
                    torque_fluctuation: fx.torque_fluctuation,
                    noise: None,
                    contact_loss: fx.contact_loss,
                };
                let (t1, t2): (Vec<f64>, Vec<f64>) =
                    times.iter().map(|&t| drive.torques(t)).unzip();
                let sol = match periodic::solve(&PeriodicProblem {
                    model: &model,
                    transfers: &transfers,
                    k: &exc.k_m_n_per_m,
                    y_s: &exc.y_s_m,
                    load_n: w0,
                    motor_torque: &t1,
                    load_torque: &t2,
                    contact_loss: fx.contact_loss,
                    tol: self.settings.periodic_tol,
                }) {
                    Ok(s) => s,
                    Err(_) if fx.contact_loss => {
                        // Strong contact loss can stall the semismooth Newton iteration: fall
                        // back to time integration until steady (documented).
                        let mut s = self.clone();
                        s.settings.method = Method::Transient(Integrator::Newmark { substeps: 4 });
                        s.settings.duration = Duration::UntilSteady {
                            tol: 1e-4,
                            max_periods: 400,
                        };
                        let mut r = s.run_unchecked(c)?;
                        r.info.method = format!("periodic -> {} (fallback)", r.info.method);
                        return Ok(r);
                    }
                    Err(e) => return Err(e.into()),
                };
                let reps = keep;
                let rep =
                    |v: &[f64]| -> Vec<f64> { (0..reps).flat_map(|_| v.iter().copied()).collect() };
                Ok(RunResult {
                    speed_hz: c.speed_hz,
                    pinion_torque_nm: c.pinion_torque_nm,
                    pinion_teeth: p.pinion_teeth,
                    gear_teeth: p.gear_teeth,
                    pinion_base_radius_m: p.pinion_base_radius_m,
                    revs: revs * reps as u32,
                    pinion_angle_rad: (0..n * reps)
                        .map(|j| exc.angle0_rad + j as f64 * step)
                        .collect(),
                    te_m: rep(&sol.te_m),
                    static_te_m: rep(&exc.y_s_m),
                    force_n: rep(&sol.force_n),
                    load_n: w0,
                    info: RunInfo {
                        method: "periodic".into(),
                        periods_simulated: 0,
                        last_change: 0.0,
                        steady: true,
                        gmres_iterations: sol.gmres_iterations,
                        newton_iterations: sol.newton_iterations,
                        rhs_evals: 0,
                        contact_lost_fraction: sol.contact_lost_fraction,
                    },
                })
            }
            Method::Transient(integrator) => {
                let noise = fx
                    .speed_fluctuation
                    .filter(|s| s.rms_rad_per_s > 0.0)
                    .map(|s| PhaseNoise::new(&s));
                let has_noise = noise.is_some();
                let drive = Drive {
                    model: &model,
                    exc: &exc,
                    omega_s: TAU * c.speed_hz,
                    load_n: w0,
                    torque_fluctuation: fx.torque_fluctuation,
                    noise,
                    contact_loss: fx.contact_loss,
                };
                let extra = usize::from(has_noise);
                let tr = transient::integrate(
                    &drive,
                    integrator,
                    self.settings.duration,
                    n,
                    period,
                    keep + extra,
                    None,
                )?;
                let name = match integrator {
                    Integrator::Dopri5 { rtol } => format!("dopri5 rtol={rtol:e}"),
                    Integrator::Newmark { substeps } => format!("newmark substeps={substeps}"),
                };
                // Output on a uniform angle grid: with speed fluctuation the samples are
                // uniform in time only, so resample in angle.
                let phi0 = (tr.pinion_angle_rad[0] / step).ceil() * step;
                let kept_n = n * tr.periods_kept.min(keep);
                let angles: Vec<f64> = (0..kept_n).map(|j| phi0 + j as f64 * step).collect();
                let interp = |src: &[f64]| -> Vec<f64> {
                    if !has_noise {
                        return src[src.len() - kept_n..].to_vec();
                    }
                    let a = &tr.pinion_angle_rad;
                    let mut i = 0;
                    angles
                        .iter()
                        .map(|&phi| {
                            while i + 2 < a.len() && a[i + 1] < phi {
                                i += 1;
                            }
                            let f = ((phi - a[i]) / (a[i + 1] - a[i])).clamp(0.0, 1.0);
                            src[i] + f * (src[i + 1] - src[i])
                        })
                        .collect()
                };
                let te = interp(&tr.te_m);
                let force = interp(&tr.force_n);
                let angles = if has_noise {
                    angles
                } else {
                    tr.pinion_angle_rad[tr.pinion_angle_rad.len() - kept_n..].to_vec()
                };
                let static_te = angles.iter().map(|&phi| exc.at(phi).1).collect();
                Ok(RunResult {
                    speed_hz: c.speed_hz,
                    pinion_torque_nm: c.pinion_torque_nm,
                    pinion_teeth: p.pinion_teeth,
                    gear_teeth: p.gear_teeth,
                    pinion_base_radius_m: p.pinion_base_radius_m,
                    revs: revs * (kept_n / n) as u32,
                    pinion_angle_rad: angles,
                    te_m: te,
                    static_te_m: static_te,
                    force_n: force,
                    load_n: w0,
                    info: RunInfo {
                        method: name,
                        periods_simulated: tr.periods_simulated,
                        last_change: tr.last_change,
                        steady: tr.steady,
                        gmres_iterations: 0,
                        newton_iterations: 0,
                        rhs_evals: tr.stats.rhs_evals,
                        contact_lost_fraction: tr.contact_lost_fraction,
                    },
                })
            }
        }
    }
}
