//! Global assembly: the sparsity pattern once per model and DOF map, element matrices in
//! parallel into it, load vectors, and the glue from model elements to element kernels.

pub mod assemble;
pub mod glue;
pub mod loads;
pub mod pattern;
pub mod quality;

pub use assemble::{assemble, element_action, DofFrame, ElemMatrix, ElementFailure};
pub use glue::Library;
pub use pattern::Pattern;
