//! FE-core pipeline on the ~100k-DOF hexa8 block (`meshes/block_hexa8_32x32x32.bdf`: 35 937
//! GRID, 32 768 CHEXA, 104 544 free DOF): model build, sparsity pattern, parallel assembly of
//! K, symbolic factorization (ordering), numeric Cholesky, one solve. Parse alone is in
//! `benches/parse.rs`.
//!
//! Run: `cargo bench --bench fe_core`.

use criterion::{criterion_group, criterion_main, Criterion};
use gearfe::assembly::{assemble, Library, Pattern};
use gearfe::solvers::factor::SymbolicFactor;
use std::hint::black_box;
use std::path::Path;

const MESH: &str = "meshes/block_hexa8_32x32x32.bdf";

fn fe_core(c: &mut Criterion) {
    let (model, _, _, _) =
        gearfe::cli::run::load_model(Path::new(MESH)).unwrap_or_else(|f| panic!("{}", f.render()));
    let lib = Library::for_model(&model);
    let touched =
        gearfe::assembly::assemble::touched_components(&model, |e| lib.touched(&model, e));
    let spc = model.subcases[0].spc;
    let (dofs, _, _) = gearfe::model::constraints::dof_map(&model, spc, &touched);
    let pattern = Pattern::build(&model, &dofs);
    let k = assemble(&model, &dofs, &pattern, |e| lib.stiffness(&model, e)).expect("assembly");
    let sym = SymbolicFactor::analyze(&pattern).expect("symbolic");
    let fac = sym.factor(&k).expect("numeric");
    eprintln!(
        "block 32^3: n = {}, nnz(K lower) = {}, nnz(L) = {}",
        pattern.n(),
        pattern.nnz(),
        sym.nnz_l()
    );
    let rhs = vec![1.0; pattern.n()];

    let mut g = c.benchmark_group("fe_core_hexa8_32x32x32");
    g.sample_size(10);
    g.bench_function("model_build", |b| {
        b.iter(|| black_box(gearfe::cli::run::load_model(Path::new(MESH)).is_ok()))
    });
    g.bench_function("pattern", |b| {
        b.iter(|| black_box(Pattern::build(&model, &dofs).nnz()))
    });
    g.bench_function("assemble_k", |b| {
        b.iter(|| {
            black_box(assemble(&model, &dofs, &pattern, |e| lib.stiffness(&model, e)).is_ok())
        })
    });
    g.bench_function("symbolic_factor", |b| {
        b.iter(|| black_box(SymbolicFactor::analyze(&pattern).is_ok()))
    });
    g.bench_function("numeric_factor", |b| {
        b.iter(|| black_box(sym.factor(&k).is_ok()))
    });
    g.bench_function("solve_one_rhs", |b| {
        b.iter(|| black_box(fac.solve(&rhs)[0]))
    });
    g.finish();
}

criterion_group!(benches, fe_core);
criterion_main!(benches);
