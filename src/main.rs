//! The `gearfe` binary: parse arguments, call the library, map the outcome to an exit code.
use clap::Parser;
use std::process::ExitCode;

/// Keep freed memory in the process (glibc malloc): by default every block above 128 kB is
/// its own mmap, returned on free, so each Lanczos step, factorization and assembly buffer
/// faulted in (and zeroed) fresh pages. On this VM a minor fault costs ~2.4 us: the 11,520-DOF
/// cube took 52k faults and 0.12 s of system time. With a 32 MB mmap threshold and no trimming:
/// 43k faults, wall 566 -> 541 ms (3,630 DOF: 122 -> 115 ms), min of 9 and 21 interleaved runs.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn keep_freed_memory() {
    extern "C" {
        fn mallopt(param: std::ffi::c_int, value: std::ffi::c_int) -> std::ffi::c_int;
    }
    // glibc <malloc.h>: M_TRIM_THRESHOLD -1, M_TOP_PAD -2, M_MMAP_THRESHOLD -3. A failed
    // mallopt (returns 0) only leaves the defaults in place.
    // SAFETY: mallopt only sets allocator parameters; called before any other thread exists.
    unsafe {
        mallopt(-3, 32 << 20);
        mallopt(-1, std::ffi::c_int::MAX);
        mallopt(-2, 64 << 20);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn keep_freed_memory() {}

fn main() -> ExitCode {
    keep_freed_memory();
    gearfe::fsio::install_signal_cleanup();
    let cli = match gearfe::cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match gearfe::cli::dispatch(&cli) {
        Ok(gearfe::cli::Outcome::Success) => ExitCode::SUCCESS,
        Ok(gearfe::cli::Outcome::ChecksFailed) => ExitCode::from(1),
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(2)
        }
    }
}
