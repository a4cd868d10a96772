//! Dynamic TE benchmarks (issue 6 done-when): a 41-speed sweep (2:12:0.25 Hz) of 2 s simulated
//! each (the thesis' run length) on the thesis steel set, with the adaptive Dormand-Prince
//! integrator and with Newmark, target < 20 s on 2 cores; for comparison the same sweep with the
//! direct periodic solver (the default), one periodic run and the modal analysis.
//!
//! Run: `cargo bench --bench dte` (release profile; numbers in docs/DTE.md 7). On a shared
//! machine compare with the process CPU time from `cargo run --release --example dte_report --
//! --timing`.

use criterion::{criterion_group, criterion_main, Criterion};
use gearfe::gear::dynamic::{
    effects::DynEffects,
    modal,
    model::Model,
    params::DynParams,
    simulate::{excitation_for, Conditions, Method, Simulator, SolverSettings},
    sweep,
    transient::{Duration, Integrator},
};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration as StdDuration;

fn deck(name: &str) -> DynParams {
    DynParams::read(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("decks/dte")
            .join(name),
    )
    .unwrap()
}

fn sim(p: &DynParams, method: Method, duration: Duration) -> Simulator {
    Simulator::new(
        p.clone(),
        excitation_for(p).unwrap(),
        SolverSettings {
            method,
            duration,
            ..Default::default()
        },
    )
}

fn bench(c: &mut Criterion) {
    let p = deck("thesis-steel.toml");
    let speeds = sweep::parse_speeds("2:12:0.25").unwrap();
    assert_eq!(speeds.len(), 41);
    let fx = DynEffects::default();
    let two_s = Duration::Fixed { seconds: 2.0 };
    let mut g = c.benchmark_group("dte");
    g.sample_size(10);
    g.warm_up_time(StdDuration::from_millis(500));
    g.measurement_time(StdDuration::from_secs(5));
    for (name, method) in [
        (
            "sweep_41_speeds_2s_dopri5_rtol1e-6",
            Method::Transient(Integrator::Dopri5 { rtol: 1e-6 }),
        ),
        (
            "sweep_41_speeds_2s_newmark_1_substep",
            Method::Transient(Integrator::Newmark { substeps: 1 }),
        ),
    ] {
        let s = sim(&p, method, two_s);
        g.bench_function(name, |b| {
            b.iter(|| {
                let r = sweep::sweep(&s, &speeds, 40.0, &fx, &|| {});
                assert!(r.iter().all(|x| x.is_ok()));
                black_box(r)
            })
        });
    }
    let per = sim(&p, Method::Periodic, two_s);
    g.bench_function("sweep_41_speeds_periodic", |b| {
        b.iter(|| black_box(sweep::sweep(&per, &speeds, 40.0, &fx, &|| {})))
    });
    g.bench_function("run_8hz_periodic", |b| {
        b.iter(|| {
            black_box(
                per.run(&Conditions {
                    speed_hz: 8.0,
                    pinion_torque_nm: 40.0,
                    effects: fx.clone(),
                })
                .unwrap(),
            )
        })
    });
    g.bench_function("modes_12dof", |b| {
        b.iter(|| black_box(modal::modes(&Model::new(&p, &fx)).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
