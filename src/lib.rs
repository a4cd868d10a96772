//! gearfe: a finite-element engine with a gearbox modal solver and gear transmission-error
//! (TE) solvers.
//!
//! Module dependencies flow one way (see `docs/ARCHITECTURE.md`):
//! `diag, ids, limits, material, fsio, plot, dsp, formats` (foundations) -> [`deck`] -> [`model`] -> [`elements`] ->
//! [`assembly`] -> [`solvers`] -> [`gear`] -> [`signal`] / [`compare`] -> [`output`] -> [`cli`].
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
// Diagnostics are rich (span, notes, help) and only travel on error paths.
#![allow(clippy::result_large_err)]

pub mod diag;
pub mod dsp;
pub mod formats;
pub mod fsio;
pub mod ids;
pub mod limits;
pub mod material;
pub mod plot;

pub mod assembly;
pub mod cli;
pub mod compare;
pub mod deck;
pub mod elements;
pub mod gear;
pub mod model;
pub mod output;
pub mod signal;
pub mod solvers;
