//! Overall gearbox FE model (thesis ch. 4): a parametric casing of plates with bearing bosses,
//! bores and stitch-welded reinforcing patches, shafts as beams with pin flags, gears as CONM2,
//! the mesh and bearings as GENELs, rubber mounts as CELAS; its normal modes classified by
//! strain energy, and the bearing-support stiffness for the 12-DOF model (`docs/GEARBOX.md`).
//!
//! - [`config`]: the `gearfe-gearbox/1` TOML file (every key has a default).
//! - [`generate`]: the deck generator ([`generate::generate`]).
//! - [`analysis`]: assembly, modes (shift-invert Lanczos), classification, support stiffness.

pub mod analysis;
pub mod config;
pub mod generate;
pub mod study;

pub use analysis::{GearboxMode, ModeClass, SupportStiffness};
pub use config::GearboxConfig;
pub use generate::{generate, DeckOptions, GearboxDeck, Part};
