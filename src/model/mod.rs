//! The resolved model: every cross-reference checked, coordinates in the basic system,
//! properties and materials copied into the elements that use them, load and constraint sets
//! combined. Built from a [`crate::deck`] representation by [`build::build_model`], which reports
//! every problem at once.

pub mod build;
pub mod constraints;
pub mod coord;
pub mod dofs;
pub mod ranges;

use crate::diag::Span;
use crate::ids::{CoordId, ElemId, GridId, NodeIdx, SetId};
use crate::material::Isotropic;
use nalgebra::{DMatrix, Matrix3, Vector3};
use std::collections::{BTreeMap, HashMap};

pub use coord::{CoordKind, CoordSystem};
pub use dofs::{ConstraintReason, DofMap, DofState};

/// Solution sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sol {
    /// SOL 101 linear statics.
    Statics,
    /// SOL 103 normal modes.
    Modes,
    /// SOL 106 nonlinear statics (gap contact).
    Nonlinear,
}

impl Sol {
    pub fn number(self) -> u32 {
        match self {
            Sol::Statics => 101,
            Sol::Modes => 103,
            Sol::Nonlinear => 106,
        }
    }
}

/// A grid point (or scalar point) resolved to basic.
#[derive(Clone, Debug)]
pub struct Node {
    pub id: GridId,
    /// Position in basic.
    pub x: Vector3<f64>,
    /// Output/displacement system id (0 = basic).
    pub cd: CoordId,
    /// Rotation from CD components to basic (u_basic = frame u_cd); `None` when CD is basic.
    pub frame: Option<Matrix3<f64>>,
    /// Permanent SPC components (GRID PS), bit c = component c+1.
    pub ps: u8,
    /// 6 for a GRID, 1 for a scalar point.
    pub ncomp: u8,
    pub span: Option<Span>,
}

/// Solid element shapes (NASTRAN connectivity order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolidShape {
    Hexa8,
    Penta6,
    Tetra4,
    Tetra10,
}

/// Options for hexahedra (PSOLID ISOP / model-wide choice).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SolidFormulation {
    /// Full 2x2x2 Gauss integration (NASTRAN-95 CIHEX1, CalculiX C3D8): PSOLID IN=2 or
    /// ISOP=FULL.
    Full,
    /// 3x3x3 Gauss integration of the trilinear hexa: PSOLID IN=3 (ISOP not FULL).
    Full3,
    /// Incompatible modes against shear locking (CalculiX C3D8I-like); the default (IN blank
    /// or BUBBLE), as MSC's bubble functions.
    #[default]
    IncompatibleModes,
}

/// Beam/bar section (PBAR, constant-section PBEAM).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BarSection {
    pub a: f64,
    pub i1: f64,
    pub i2: f64,
    pub i12: f64,
    pub j: f64,
    /// Shear area factors; `None` = no shear flexibility (NASTRAN CBAR default).
    pub k1: Option<f64>,
    pub k2: Option<f64>,
    /// Non-structural mass per length.
    pub nsm: f64,
}

/// Shell property (PSHELL) resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct ShellSection {
    /// Membrane material (MID1) and thickness.
    pub membrane: Option<Isotropic>,
    pub t: f64,
    /// Bending material (MID2) and 12 I / T^3.
    pub bending: Option<Isotropic>,
    pub bending_ratio: f64,
    /// Transverse shear material (MID3) and TS / T.
    pub shear: Option<Isotropic>,
    pub shear_ratio: f64,
    pub nsm: f64,
    /// Fibre distances for stress output (default -T/2, +T/2).
    pub z1: f64,
    pub z2: f64,
}

/// Gap property (PGAP) resolved.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GapProperty {
    pub u0: f64,
    pub f0: f64,
    /// Closed axial stiffness; `None` = automatic (documented estimate from the adjacent
    /// structure).
    pub ka: Option<f64>,
    /// Open axial stiffness; `None` = QRG default 1e-14 KA.
    pub kb: Option<f64>,
    /// Closed transverse stiffness; `None` = QRG default MU1 KA.
    pub kt: Option<f64>,
    pub mu1: f64,
    pub mu2: f64,
}

/// What kind of element and the data its kernel needs.
#[derive(Clone, Debug)]
pub enum ElementKind {
    Solid {
        shape: SolidShape,
        nodes: Vec<NodeIdx>,
        mat: Isotropic,
        formulation: SolidFormulation,
    },
    /// CBAR / CBEAM.
    Bar {
        nodes: [NodeIdx; 2],
        mat: Isotropic,
        section: BarSection,
        /// Orientation vector in basic.
        v: Vector3<f64>,
        /// Pin flags at A and B, bit c = component c+1 in the element system.
        pins: [u8; 2],
        /// Offsets in basic.
        offsets: [Vector3<f64>; 2],
        beam: bool,
    },
    /// CELAS1 / CELAS2. A `None` end is grounded.
    Spring {
        dofs: [Option<(NodeIdx, u8)>; 2],
        k: f64,
        ge: f64,
        s: f64,
    },
    /// CONM2: mass, offset of the centre of gravity from the grid and inertia about it, both
    /// in the CID frame `frame` (columns = CID axes in basic at the grid; identity for CID 0
    /// and for CID = -1, where the offset was converted to basic).
    Mass {
        node: NodeIdx,
        mass: f64,
        offset: [f64; 3],
        /// I11, I21, I22, I31, I32, I33 as entered.
        inertia: [f64; 6],
        frame: Matrix3<f64>,
    },
    /// GENEL: UI and UD DOFs (grid, 0-based component in the grid's CD frame), the K or Z
    /// matrix over UI, and S over UI x UD (computed from rigid-body motion when the card has
    /// UD but no S).
    Genel {
        ui: Vec<(NodeIdx, u8)>,
        ud: Vec<(NodeIdx, u8)>,
        flexibility: bool,
        kz: DMatrix<f64>,
        s: Option<DMatrix<f64>>,
    },
    /// CTRIA3, CQUAD4, CTRIA6, CQUAD8.
    Shell {
        nodes: Vec<NodeIdx>,
        section: ShellSection,
        /// Material direction: angle THETA [deg] or MCID x-axis projected, in basic.
        theta_deg: f64,
        mcid_axis: Option<Vector3<f64>>,
        zoffs: f64,
        /// Corner thicknesses (TFLAG = 0), `None` = T of the property.
        corner_t: Option<Vec<f64>>,
    },
    /// CPLSTNi / CPLSTSi.
    Plane {
        nodes: Vec<NodeIdx>,
        mat: Isotropic,
        t: f64,
        plane_strain: bool,
    },
    /// CGAP.
    Gap {
        nodes: [NodeIdx; 2],
        prop: GapProperty,
        /// Orientation vector in basic (defines the lateral directions).
        v: Vector3<f64>,
        /// Gap x axis in basic when it does not come from GA -> GB (CGAP CID: the system's x
        /// axis; the grids may then coincide).
        x_axis: Option<Vector3<f64>>,
    },
}

/// One element with its identity.
#[derive(Clone, Debug)]
pub struct Element {
    pub id: ElemId,
    /// The card name, for messages and output headings.
    pub card: &'static str,
    pub kind: ElementKind,
    pub span: Option<Span>,
}

impl Element {
    /// Grid points the element connects.
    pub fn nodes(&self) -> Vec<NodeIdx> {
        match &self.kind {
            ElementKind::Solid { nodes, .. }
            | ElementKind::Shell { nodes, .. }
            | ElementKind::Plane { nodes, .. } => nodes.clone(),
            ElementKind::Bar { nodes, .. } | ElementKind::Gap { nodes, .. } => nodes.to_vec(),
            ElementKind::Spring { dofs, .. } => dofs.iter().flatten().map(|d| d.0).collect(),
            ElementKind::Mass { node, .. } => vec![*node],
            ElementKind::Genel { ui, ud, .. } => {
                let mut v: Vec<NodeIdx> = ui.iter().chain(ud).map(|d| d.0).collect();
                v.sort();
                v.dedup();
                v
            }
        }
    }
}

/// A nodal load in basic: force and moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodalLoad {
    pub node: NodeIdx,
    /// (F1, F2, F3, M1, M2, M3) in basic.
    pub fm: [f64; 6],
}

/// A pressure on an element face (PLOAD2, PLOAD4) or on a surface given by grids (PLOAD).
#[derive(Clone, Debug, PartialEq)]
pub struct PressureLoad {
    /// Index into `Model::elements`; `None` for PLOAD (grids only).
    pub element: Option<usize>,
    /// Corner pressures (one value per face corner; a uniform pressure is repeated).
    pub p: Vec<f64>,
    /// For solids: the loaded face's corner nodes (PLOAD4 G1, G3/G4). For PLOAD: the 3 or 4
    /// grids. Empty for shells.
    pub face: Vec<NodeIdx>,
    /// Load direction in basic when given (PLOAD4 N1-N3), else along the face normal.
    pub direction: Option<Vector3<f64>>,
}

/// A resolved load set (LOAD combinations expanded with their scale factors).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadSet {
    pub nodal: Vec<NodalLoad>,
    /// Gravity accelerations in basic (scaled), applied to all mass.
    pub gravity: Vec<Vector3<f64>>,
    pub pressures: Vec<PressureLoad>,
}

/// One constrained component with its enforced value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpcEntry {
    pub node: NodeIdx,
    /// 0-based component.
    pub comp: u8,
    pub value: f64,
}

/// Which results a subcase writes (case control output requests).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OutputRequests {
    pub displacement: Selection,
    pub spc_forces: Selection,
    pub element_forces: Selection,
    pub stresses: Selection,
}

/// `=ALL`, `=NONE` or a set of ids.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Selection {
    #[default]
    None,
    All,
    Ids(Vec<u32>),
}

impl Selection {
    pub fn includes(&self, id: u32) -> bool {
        match self {
            Selection::None => false,
            Selection::All => true,
            Selection::Ids(v) => v.binary_search(&id).is_ok(),
        }
    }
    pub fn is_none(&self) -> bool {
        matches!(self, Selection::None)
    }
}

/// EIGRL data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EigenRequest {
    pub sid: SetId,
    /// Frequency range [Hz].
    pub v1: Option<f64>,
    pub v2: Option<f64>,
    pub nd: Option<usize>,
    pub msglvl: i32,
    /// Normalize to unit generalized mass (true) or unit maximum component (false, NORM=MAX).
    pub norm_mass: bool,
}

/// NLPARM data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NonlinearParams {
    pub id: SetId,
    pub ninc: usize,
    pub max_iter: usize,
    pub eps_u: f64,
    pub eps_p: f64,
    pub eps_w: f64,
    /// CONV letters: which of the U (displacement), P (load), W (work) criteria must hold
    /// (default PW).
    pub conv_u: bool,
    pub conv_p: bool,
    pub conv_w: bool,
    /// INTOUT = YES/ALL: report every increment in the f06 (the JSON always has them).
    pub intout: bool,
}

/// One subcase.
#[derive(Clone, Debug, PartialEq)]
pub struct Subcase {
    pub id: u32,
    pub label: String,
    pub load: Option<SetId>,
    pub spc: Option<SetId>,
    pub method: Option<SetId>,
    pub nlparm: Option<SetId>,
    pub output: OutputRequests,
}

/// Model-wide parameters (PARAM cards).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// PARAM,AUTOSPC (default YES as in MSC Nastran SOL 101/103).
    pub autospc: bool,
    /// PARAM,WTMASS: multiplies all mass (default 1).
    pub wtmass: f64,
    /// PARAM,COUPMASS as given in the deck (`None`: not given). Use [`Params::coupled_mass`]
    /// and [`Params::solid_consistent_mass`], which apply the defaults.
    pub coupmass: Option<i64>,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            autospc: true,
            wtmass: 1.0,
            coupmass: None,
        }
    }
}

impl Params {
    /// Consistent mass for bars, beams, shells and plane elements: COUPMASS > 0. Not given
    /// (NASTRAN's default -1) or <= 0: lumped.
    pub fn coupled_mass(&self) -> bool {
        matches!(self.coupmass, Some(v) if v > 0)
    }

    /// Consistent mass for solids (CHEXA, CPENTA, CTETRA): unless COUPMASS <= 0 is given
    /// explicitly. NASTRAN-95 (CIHEX1, CTETRA, CWEDGE) and CalculiX use consistent solid mass;
    /// lumped corner masses of a coarse hexa mesh lower torsion by ~6 % (docs/ELEMENTS.md).
    pub fn solid_consistent_mass(&self) -> bool {
        self.coupmass.is_none_or(|v| v > 0)
    }
}

/// The resolved model.
#[derive(Clone, Debug, Default)]
pub struct Model {
    pub title: String,
    pub sol: Option<Sol>,
    /// Sorted by id.
    pub nodes: Vec<Node>,
    pub node_of: HashMap<GridId, NodeIdx>,
    pub coords: BTreeMap<CoordId, CoordSystem>,
    pub elements: Vec<Element>,
    pub spc_sets: BTreeMap<SetId, Vec<SpcEntry>>,
    pub load_sets: BTreeMap<SetId, LoadSet>,
    pub eigen: BTreeMap<SetId, EigenRequest>,
    pub nonlinear: BTreeMap<SetId, NonlinearParams>,
    pub subcases: Vec<Subcase>,
    pub params: Params,
}

impl Model {
    pub fn node(&self, i: NodeIdx) -> &Node {
        &self.nodes[i.idx()]
    }
    /// Components per node, for [`DofMap::new`].
    pub fn ncomp(&self) -> Vec<u8> {
        self.nodes.iter().map(|n| n.ncomp).collect()
    }
}
