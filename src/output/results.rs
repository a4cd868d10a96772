//! The results of a deck run, as serialised to `gearfe-results/1` JSON and rendered as the
//! f06-like report and CSV tables.

use serde::Serialize;
use std::collections::BTreeMap;

pub const FORMAT: &str = "gearfe-results/1";

/// Six components of a grid vector in the grid's CD system.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct GridRow {
    pub grid: u32,
    pub cd: u32,
    pub t1: f64,
    pub t2: f64,
    pub t3: f64,
    pub r1: f64,
    pub r2: f64,
    pub r3: f64,
}

impl GridRow {
    pub fn values(&self) -> [f64; 6] {
        [self.t1, self.t2, self.t3, self.r1, self.r2, self.r3]
    }
    pub fn new(grid: u32, cd: u32, v: [f64; 6]) -> Self {
        GridRow {
            grid,
            cd,
            t1: v[0],
            t2: v[1],
            t3: v[2],
            r1: v[3],
            r2: v[4],
            r3: v[5],
        }
    }
}

/// Named result values of one element (forces or stresses); the keys are documented per
/// element in `docs/OUTPUTS.md`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ElementRow {
    pub element: u32,
    pub card: String,
    #[serde(flatten)]
    pub values: BTreeMap<String, f64>,
}

/// One normal mode.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ModeRow {
    pub mode: usize,
    pub eigenvalue: f64,
    pub radians: f64,
    pub frequency_hz: f64,
    pub generalized_mass: f64,
    pub generalized_stiffness: f64,
    pub residual: f64,
}

/// Sturm-sequence check of a modal solution.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SturmRow {
    pub shift: f64,
    pub count_below_upper: usize,
    pub found: usize,
}

/// One mode shape at the requested grids (DISPLACEMENT selection), grid CD frames,
/// normalised as the EIGRL NORM says.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ModeShape {
    pub mode: usize,
    pub frequency_hz: f64,
    pub grids: Vec<GridRow>,
}

/// Results of one subcase.
#[derive(Clone, Debug, Serialize, Default)]
pub struct SubcaseResults {
    pub id: u32,
    pub label: String,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub displacements: Vec<GridRow>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub spc_forces: Vec<GridRow>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub applied_loads_resultant: Vec<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub modes: Vec<ModeRow>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sturm: Option<SturmRow>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub mode_shapes: Vec<String>,
    /// Mode shapes at the DISPLACEMENT-selected grids.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub eigenvectors: Vec<ModeShape>,
    pub element_forces: Vec<ElementRow>,
    pub stresses: Vec<ElementRow>,
    /// Extra per-solution data (e.g. gap states per increment), solution-specific.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub extra: BTreeMap<String, serde_json::Value>,
    /// Relative equilibrium residual of the solve.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual: Option<f64>,
    /// SOL 106: per-increment convergence and gap results.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nonlinear: Option<NonlinearOutput>,
}

/// Resolved PGAP values of one gap (KA possibly automatic).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct GapPropertyRow {
    pub element: u32,
    pub ka: f64,
    pub kb: f64,
    pub kt: f64,
    pub mu1: f64,
    pub mu2: f64,
    pub u0: f64,
    pub f0: f64,
    /// KA was blank: ka = factor x adjacent_stiffness.
    pub ka_automatic: bool,
    pub adjacent_stiffness: f64,
}

/// SOL 106 results of one subcase: gap forces (element axes, axial compression positive),
/// status (open / closed (frictionless) / stick / slip) and relative displacements per
/// increment, and at the end of the subcase.
#[derive(Clone, Debug, Serialize, Default, PartialEq)]
pub struct NonlinearOutput {
    /// NLPARM id and values used.
    pub nlparm: u32,
    pub ninc: usize,
    pub max_iter: usize,
    pub conv: String,
    pub eps_u: f64,
    pub eps_p: f64,
    pub eps_w: f64,
    /// INTOUT: the f06 lists every increment's gaps (the JSON always does).
    pub intout: bool,
    pub increments: Vec<crate::solvers::nonlinear::IncrementResult>,
    pub gaps: Vec<crate::solvers::nonlinear::GapRow>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub gap_properties: Vec<GapPropertyRow>,
}

/// One diagnostic as JSON.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct DiagnosticRow {
    pub severity: String,
    pub code: String,
    pub message: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub column: Option<u32>,
}

/// Model size summary.
#[derive(Clone, Debug, Serialize, Default, PartialEq)]
pub struct ModelSummary {
    pub grids: usize,
    pub elements: usize,
    pub g_set: usize,
    pub f_set: usize,
    pub spc_components: usize,
    pub autospc_components: usize,
    pub nnz: usize,
}

/// A whole run.
#[derive(Clone, Debug, Serialize)]
pub struct RunResults {
    pub format: &'static str,
    pub engine: String,
    pub deck: String,
    pub title: String,
    pub solution: u32,
    pub model: ModelSummary,
    pub subcases: Vec<SubcaseResults>,
    pub diagnostics: Vec<DiagnosticRow>,
    pub timing_s: BTreeMap<String, f64>,
    pub outputs: Vec<String>,
}

impl RunResults {
    pub fn new(deck: String, title: String, solution: u32) -> Self {
        RunResults {
            format: FORMAT,
            engine: format!("gearfe {}", env!("CARGO_PKG_VERSION")),
            deck,
            title,
            solution,
            model: ModelSummary::default(),
            subcases: Vec::new(),
            diagnostics: Vec::new(),
            timing_s: BTreeMap::new(),
            outputs: Vec::new(),
        }
    }
}
