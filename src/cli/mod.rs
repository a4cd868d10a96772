//! Command-line interface: argument types per subcommand (one file each) and dispatch.
//!
//! Exit codes (documented in README and `docs/CLI.md`): 0 success; 1 the run completed but an
//! acceptance check failed (e.g. `compare` tolerances); 2 input, usage or internal error.

use clap::{Parser, Subcommand};

pub mod bench;
pub mod check;
pub mod compare;
pub mod compliance;
pub mod diagnose;
pub mod dte;
pub mod gearbox;
pub mod recover;
pub mod report;
pub mod run;
pub mod spectrum;
pub mod ste;
pub mod te_from_edges;

/// What a command reports back to `main`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Exit code 0.
    Success,
    /// Exit code 1: ran, but acceptance checks failed.
    ChecksFailed,
}

/// A command failure (exit code 2). The message is already fully formatted (it may hold
/// rendered diagnostics spanning several lines).
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct CliError {
    pub message: String,
}

impl CliError {
    pub fn new(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
        }
    }
}

impl From<crate::fsio::WriteError> for CliError {
    fn from(e: crate::fsio::WriteError) -> Self {
        CliError::new(format!("error: {e}"))
    }
}

impl From<crate::fsio::OutputSetError> for CliError {
    fn from(e: crate::fsio::OutputSetError) -> Self {
        CliError::new(format!("error: {e}"))
    }
}

impl From<crate::formats::FormatError> for CliError {
    fn from(e: crate::formats::FormatError) -> Self {
        CliError::new(format!("error: {e}"))
    }
}

impl From<crate::plot::PlotError> for CliError {
    fn from(e: crate::plot::PlotError) -> Self {
        CliError::new(format!("error: {e}"))
    }
}

#[derive(Parser, Debug)]
#[command(name = "gearfe", version, about = "Finite elements and gear transmission error", long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a bulk-data deck (SOL 101 statics, SOL 103 normal modes, SOL 106 gap contact).
    Run(run::RunArgs),
    /// Parse and validate a deck only; print every diagnostic (exit 0 clean, 2 errors).
    Check(check::CheckArgs),
    /// Benchmark assembly, factorization and eigen-analysis and print a table.
    Bench(bench::BenchArgs),
    /// Loaded static transmission error of a gear pair over the basic mesh period.
    Ste(ste::SteArgs),
    /// Dynamic TE of the 12-DOF gear-shaft-bearing model over a speed sweep.
    Dte(dte::DteArgs),
    /// Turn raw encoder edges (and a swap pair) into TE records.
    TeFromEdges(te_from_edges::TeFromEdgesArgs),
    /// Order spectrum of a TE record.
    Spectrum(spectrum::SpectrumArgs),
    /// Compare the model with measured TE records.
    Compare(compare::CompareArgs),
    /// Find which physical effect the model is missing.
    Diagnose(diagnose::DiagnoseArgs),
    /// Tooth compliance matrices and contact vectors from FE; writes tooth-compliance/1.
    Compliance(compliance::ComplianceArgs),
    /// Generate the overall gearbox FE deck, its modes and the bearing-support stiffness.
    Gearbox(gearbox::GearboxArgs),
}

/// Run a parsed command line.
pub fn dispatch(cli: &Cli) -> Result<Outcome, CliError> {
    match &cli.command {
        Command::Run(a) => run::run(a),
        Command::Check(a) => check::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Ste(a) => ste::run(a),
        Command::Dte(a) => dte::run(a),
        Command::TeFromEdges(a) => te_from_edges::run(a),
        Command::Spectrum(a) => spectrum::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Diagnose(a) => diagnose::run(a),
        Command::Compliance(a) => compliance::run(a),
        Command::Gearbox(a) => gearbox::run(a),
    }
}

/// Placeholder for commands whose issue has not landed yet (none left; kept for new stubs).
#[allow(dead_code)]
pub(crate) fn not_yet(name: &str) -> Result<Outcome, CliError> {
    Err(CliError::new(format!(
        "error: `gearfe {name}` is not implemented yet"
    )))
}
