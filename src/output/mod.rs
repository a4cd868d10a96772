//! FE result outputs: f06-like report, `gearfe-results/1` JSON, CSV, VTK.

pub mod csv;
pub mod f06;
pub mod finite;
pub mod results;
pub mod vtk;

pub use results::RunResults;
