//! Thread-count determinism of the modal solver: the same deck solved inside a 1-thread and a
//! 2-thread rayon pool gives bit-identical eigenvalues and shapes. The arithmetic order is fixed
//! independent of the pool (assembly in fixed element chunks summed in chunk order; Lanczos
//! kernels sequential below `factor::PAR_MIN_ORDER`; the speculative Sturm point computed and
//! factored the same way with one thread or two).

use gearfe::cli::run::{run_deck, RunOutput};
use std::path::Path;

fn run_in(threads: usize, deck: &str) -> RunOutput {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| match run_deck(Path::new(deck)) {
        Ok(o) => o,
        Err(f) => panic!("{deck} failed:\n{}", f.render()),
    })
}

/// Largest relative difference of the eigenvalues (above the rigid-body level) and the
/// largest absolute difference of the mass-normalised shapes, 1 vs 2 threads.
fn thread_difference(deck: &str) -> (f64, f64, usize) {
    let (a, b) = (run_in(1, deck), run_in(2, deck));
    let (ma, mb) = (&a.modal[0].modes, &b.modal[0].modes);
    assert_eq!(ma.len(), mb.len(), "{deck}: mode count differs");
    assert_eq!(ma.shifts, mb.shifts, "{deck}: shift sequence differs");
    assert_eq!(
        ma.stats.factorizations, mb.stats.factorizations,
        "{deck}: factorization count differs"
    );
    let top = ma.eigenvalues.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let mut dl = 0.0f64;
    for (x, y) in ma.eigenvalues.iter().zip(&mb.eigenvalues) {
        dl = dl.max((x - y).abs() / x.abs().max(1e-8 * top));
    }
    let mut ds = 0.0f64;
    for c in 0..ma.len() {
        for r in 0..ma.shapes.nrows() {
            ds = ds.max((ma.shapes[(r, c)] - mb.shapes[(r, c)]).abs());
        }
    }
    (dl, ds, ma.len())
}

/// Peer deck plate_cquad4_103 (20 x 20 CQUAD4, simply supported, 6 modes).
#[test]
fn plate_cquad4_modes_independent_of_thread_count() {
    let (dl, ds, n) = thread_difference("tests/golden/peer/decks/plate_cquad4_103.bdf");
    eprintln!("plate: {n} modes, eigenvalue rel diff {dl:e}, shape diff {ds:e}");
    assert!(dl <= 1e-12, "eigenvalues differ by {dl:e} relative");
    assert!(ds <= 1e-12, "mode shapes differ by {ds:e}");
}

/// Peer deck block_chexa_103 (CHEXA block, 6 modes).
#[test]
fn block_chexa_modes_independent_of_thread_count() {
    let (dl, ds, n) = thread_difference("tests/golden/peer/decks/block_chexa_103.bdf");
    eprintln!("block: {n} modes, eigenvalue rel diff {dl:e}, shape diff {ds:e}");
    assert!(dl <= 1e-12, "eigenvalues differ by {dl:e} relative");
    assert!(ds <= 1e-12, "mode shapes differ by {ds:e}");
}
