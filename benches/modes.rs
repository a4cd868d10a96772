//! Normal-modes benchmarks on the peers' hexa8 cube (`deck::generate::hexa8_block_deck`, the
//! Rust twin of tools/bench/gen_block.py): lowest 20 modes (ordering + symbolic + factorizations +
//! block Lanczos + post-processing), and the Cholesky of K with METIS nested dissection vs
//! AMD (the statics path).
//!
//! `cargo bench --bench modes -- --quick`; sizes from GEARFE_BENCH_N (comma separated cube
//! edge counts, default "10,16").

use criterion::{criterion_group, criterion_main, Criterion};
use gearfe::assembly::{self, Library, Pattern};
use gearfe::solvers::factor::SymbolicFactor;
use gearfe::solvers::modes::{self, ModeRequest};
use gearfe::solvers::ordering::Ordering;
use std::time::Duration;

struct Case {
    n: usize,
    pattern: Pattern,
    k: Vec<f64>,
    m: Vec<f64>,
}

fn case(n: usize) -> Case {
    let dir = std::env::temp_dir().join("gearfe_bench_modes");
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("block_{n}.bdf"));
    std::fs::write(&path, gearfe::deck::generate::hexa8_block_deck(n, n, n, 20))
        .expect("write deck");
    let (model, _, _, _) = gearfe::cli::run::load_model(&path).expect("deck loads");
    let lib = Library::for_model(&model);
    let touched = assembly::assemble::touched_components(&model, |e| lib.touched(&model, e));
    let (dofs, _, _) = gearfe::model::constraints::dof_map(&model, model.subcases[0].spc, &touched);
    let pattern = Pattern::build(&model, &dofs);
    let k = assembly::assemble(&model, &dofs, &pattern, |e| lib.stiffness(&model, e)).expect("K");
    let m = assembly::assemble(&model, &dofs, &pattern, |e| lib.mass(&model, e)).expect("M");
    Case { n, pattern, k, m }
}

fn sizes() -> Vec<usize> {
    std::env::var("GEARFE_BENCH_N")
        .ok()
        .map(|s| s.split(',').filter_map(|t| t.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![10, 16])
}

fn bench(c: &mut Criterion) {
    for n in sizes() {
        let cs = case(n);
        let ndof = cs.pattern.n();
        // One informative run (printed once: DOFs, nnz(L), steps, solves, Sturm check).
        let r = modes::solve(&cs.pattern, &cs.k, &cs.m, &ModeRequest::lowest(20)).expect("modes");
        eprintln!(
            "block {n}^3: {ndof} DOF, nnz(K lower) {}, nnz(L) {}, f1 {:.4} Hz, f20 {:.4} Hz, {} steps, {} solves ({} vectors), {} factorizations, Sturm {}/{}, max residual {:.1e}; analyse {:.3} s factor {:.3} s iterate {:.3} s",
            cs.pattern.nnz(),
            r.nnz_l,
            r.frequency_hz(0),
            r.frequency_hz(r.len() - 1),
            r.stats.steps,
            r.stats.block_solves,
            r.stats.solved_vectors,
            r.stats.factorizations,
            r.sturm.found,
            r.sturm.count,
            r.residuals.iter().copied().fold(0.0f64, f64::max),
            r.timing.analyse,
            r.timing.factor,
            r.timing.iterate,
        );
        let mut g = c.benchmark_group(format!("modes_block_{}", cs.n));
        g.sample_size(10);
        g.measurement_time(Duration::from_secs(if ndof > 20_000 { 30 } else { 8 }));
        g.bench_function("lowest20", |b| {
            b.iter(|| modes::solve(&cs.pattern, &cs.k, &cs.m, &ModeRequest::lowest(20)))
        });
        for (name, ord) in [("nd", Ordering::NestedDissection), ("amd", Ordering::Amd)] {
            g.bench_function(format!("cholesky_{name}"), |b| {
                b.iter(|| {
                    let s = SymbolicFactor::analyze_with(&cs.pattern, ord).expect("symbolic");
                    s.factor(&cs.k).expect("factor")
                })
            });
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
