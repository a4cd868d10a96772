//! Gap contact benchmark (issue 9 done-when): a 20k-equation plane-strain contact model (two
//! blocks of eight-node quads, 10 gap pairs, displacement control, 4 increments) solved by
//! the SOL 106 gap solver, target < 5 s; and a Hertz cylinder-on-plane case at the
//! verification mesh.
//!
//! Run: `cargo bench --bench gap` (numbers in docs/PERFORMANCE.md and docs/VERIFICATION.md).

use criterion::{criterion_group, criterion_main, Criterion};
use gearfe::solvers::contact2d::{block_pair_problem, solve_hertz, HertzSpec};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let p = block_pair_problem(60, 28, 0.06, 0.028, 10, 1e-6);
    let s = p.solve().unwrap();
    eprintln!(
        "gap bench model: {} equations, {} gaps, {} factorizations, {} iterations",
        s.equations,
        s.pairs.len(),
        s.factorizations,
        s.iterations
    );
    let mut g = c.benchmark_group("gap");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("contact_20k_dof_10_gaps", |b| {
        b.iter(|| black_box(p.solve().unwrap()))
    });
    let spec = HertzSpec::new(0.02, None, 1e5);
    g.bench_function("hertz_cylinder_on_plane", |b| {
        b.iter(|| black_box(solve_hertz(&spec).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
