//! Legacy ASCII VTK (`# vtk DataFile Version 3.0`, DATASET UNSTRUCTURED_GRID) of a model's
//! mesh with point vector fields (mode shapes), readable by ParaView and VisIt.
//!
//! Points are the grids in basic coordinates (deck length units); vectors are the
//! translations T1..T3 rotated to basic. Cell types: CHEXA 12 (hexahedron), CPENTA 13
//! (wedge), CTETRA 10 / 24 (quadratic tetra), CTRIA3/CPLSTx-3 5, CQUAD4 9, CTRIA6 22,
//! CQUAD8 23, CBAR/CBEAM/CGAP/CELAS with two grids 3 (line), CONM2 and grounded springs 1
//! (vertex), GENEL 2 (poly-vertex). NASTRAN's corner and mid-side orders equal VTK's for all
//! of these. A cell-data field `element_id` and a point-data field `grid_id` identify the
//! entities.

use crate::model::{ElementKind, Model};
use std::fmt::Write as _;

/// VTK cell type of an element (by kind and grid count).
fn cell_type(kind: &ElementKind, nn: usize) -> u8 {
    match kind {
        ElementKind::Solid { .. } => match nn {
            8 => 12,
            6 => 13,
            4 => 10,
            10 => 24,
            _ => 2,
        },
        ElementKind::Shell { .. } | ElementKind::Plane { .. } => match nn {
            3 => 5,
            4 => 9,
            6 => 22,
            8 => 23,
            _ => 2,
        },
        ElementKind::Bar { .. } | ElementKind::Gap { .. } => 3,
        ElementKind::Spring { .. } => {
            if nn == 2 {
                3
            } else {
                1
            }
        }
        ElementKind::Mass { .. } => 1,
        ElementKind::Genel { .. } => 2,
    }
}

/// A named point vector field: one basic-frame vector per model node.
pub struct PointVectors<'a> {
    pub name: String,
    pub values: &'a [[f64; 3]],
}

/// Translations of a G-set vector (grid CD frames) rotated to basic, per node.
pub fn basic_translations(model: &Model, dofs: &crate::model::DofMap, g: &[f64]) -> Vec<[f64; 3]> {
    model
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let node = crate::ids::NodeIdx(i as u32);
            let c = |k: u8| dofs.g_index(node, k).map_or(0.0, |gi| g[gi]);
            let mut v = nalgebra::Vector3::new(c(0), c(1), c(2));
            if let Some(t) = n.frame {
                v = t * v;
            }
            [v.x, v.y, v.z]
        })
        .collect()
}

/// Render the mesh with the given point vector fields.
pub fn render(model: &Model, title: &str, fields: &[PointVectors]) -> String {
    let mut s = String::with_capacity(64 * model.nodes.len() * (1 + fields.len()));
    let title: String = title
        .chars()
        .filter(|c| *c != '\n')
        .take(200)
        .collect::<String>();
    let _ = writeln!(s, "# vtk DataFile Version 3.0");
    let _ = writeln!(s, "{}", if title.is_empty() { "gearfe" } else { &title });
    let _ = writeln!(s, "ASCII");
    let _ = writeln!(s, "DATASET UNSTRUCTURED_GRID");
    let _ = writeln!(s, "POINTS {} double", model.nodes.len());
    for n in &model.nodes {
        let _ = writeln!(s, "{:e} {:e} {:e}", n.x.x, n.x.y, n.x.z);
    }
    let cells: Vec<(Vec<usize>, u8, u32)> = model
        .elements
        .iter()
        .map(|e| {
            let nodes: Vec<usize> = e.nodes().iter().map(|n| n.idx()).collect();
            let t = cell_type(&e.kind, nodes.len());
            (nodes, t, e.id.0)
        })
        .filter(|c| !c.0.is_empty())
        .collect();
    let size: usize = cells.iter().map(|c| c.0.len() + 1).sum();
    let _ = writeln!(s, "CELLS {} {}", cells.len(), size);
    for (nodes, _, _) in &cells {
        let _ = write!(s, "{}", nodes.len());
        for n in nodes {
            let _ = write!(s, " {n}");
        }
        s.push('\n');
    }
    let _ = writeln!(s, "CELL_TYPES {}", cells.len());
    for (_, t, _) in &cells {
        let _ = writeln!(s, "{t}");
    }
    let _ = writeln!(s, "CELL_DATA {}", cells.len());
    let _ = writeln!(s, "SCALARS element_id int 1\nLOOKUP_TABLE default");
    for (_, _, id) in &cells {
        let _ = writeln!(s, "{id}");
    }
    let _ = writeln!(s, "POINT_DATA {}", model.nodes.len());
    let _ = writeln!(s, "SCALARS grid_id int 1\nLOOKUP_TABLE default");
    for n in &model.nodes {
        let _ = writeln!(s, "{}", n.id.0);
    }
    for f in fields {
        let name: String = f
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' || c == '.' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let _ = writeln!(s, "VECTORS {name} double");
        for v in f.values {
            let _ = writeln!(s, "{:e} {:e} {:e}", v[0], v[1], v[2]);
        }
    }
    s
}
