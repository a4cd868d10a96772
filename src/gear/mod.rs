//! Gear side: geometry, rig description, tooth compliance, loaded static TE, 12-DOF dynamic TE,
//! and the effects vocabulary as pluggable model terms.
//!
//! - [`geometry`]: spur (helical-ready) pair geometry, path of contact, contact ratio, basic
//!   mesh period.
//! - [`rig`]: `gearfe-rig/1` TOML rig / gear-pair files (`docs/RIG.md`).
//! - [`effects`]: the `diagnosis/1` effect vocabulary as typed terms with SI parameters, and
//!   which model (static, dynamic, measurement) applies each.
//! - [`compliance`]: tooth compliance sources (thin slice, Weber-type, tooth-compliance/1 files)
//!   behind one trait, ISO 6336 stiffness, the analytic file generator.
//! - [`ste`]: the loaded static TE solver (exact active set; thesis simplex option), results and
//!   the mesh excitation tables for the dynamic model. [`simplex`]: the thesis' search.
//! - [`tooth`]: rack-generated spur tooth profile (involute + trochoidal fillet) and section
//!   meshes; [`fe_compliance`]: C_B (3D) and C_c (2D) from FE, tooth-compliance/1 output.
//! - [`report`]: te-record/1, CSV/JSON tables and SVG/PNG figures of static TE runs.
//! - [`dynamic`]: the 12-DOF dynamic TE model (modes, periodic and transient responses, speed
//!   sweeps; `docs/DTE.md`).

pub mod compliance;
pub mod dynamic;
pub mod effects;
pub mod fe_compliance;
pub mod gearbox;
pub mod geometry;
pub mod report;
pub mod rig;
pub mod simplex;
pub mod ste;
pub mod tooth;

pub use effects::{Effect, EffectKind, Term, WheelSel};
pub use geometry::{GearData, PairGeometry, Wheel};
pub use rig::Rig;
pub use ste::{EvalOptions, MeshExcitation, SteModel, SteOptions, SteResult};
