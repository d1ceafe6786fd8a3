//! What `downwash field` shows of a movable ([`crate::movables`]): the JSON of its downwash on
//! the covered panels, the JSON of a region's basis matrix (paper Eq. 10), and the downwash
//! map of a region seen from above ([`super::downwash_map`]), which `downwash gla` draws too.

use super::finite::NonFinite;
use super::{PanelPatch, downwash_map};
use crate::aero::Lattice;
use crate::movables::{BasisMatrix, Movable, SplineSurface};

/// The basis matrix of a region on the lifting surface `surface_name` as JSON: one entry per
/// covered panel with its control points (`i + n_ctrl_u l`) and weights.
pub fn basis_json(
    spline: &SplineSurface,
    surface_name: &str,
    n_panels: usize,
    basis: &BasisMatrix,
) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = basis
        .rows
        .iter()
        .map(|r| {
            let range = r.start as usize..r.end as usize;
            serde_json::json!({
                "panel": r.panel,
                "coverage": r.coverage,
                "u": r.u,
                "v": r.v,
                "columns": &basis.columns[range.clone()],
                "values": &basis.values[range],
            })
        })
        .collect();
    serde_json::json!({
        "region": spline.region,
        "lifting_surface": surface_name,
        "n_panels": n_panels,
        "degree_u": spline.knots_u.degree,
        "degree_v": spline.knots_v.degree,
        "n_ctrl_u": spline.n_ctrl_u(),
        "n_ctrl_v": spline.n_ctrl_v(),
        "knots_u": spline.knots_u.knots,
        "knots_v": spline.knots_v.knots,
        "rows": rows,
    })
}

/// A movable's downwash `w` (per panel) on its covered panels, with its spline, as JSON;
/// `within` says whether its nets lie within the model's limits, if it has any.
pub fn field_json(movable: &Movable, w: &[f64], within: Option<bool>) -> serde_json::Value {
    let panels: Vec<serde_json::Value> = movable
        .basis
        .rows
        .iter()
        .map(|r| serde_json::json!({"index": r.panel, "u": r.u, "v": r.v, "coverage": r.coverage, "w": w[r.panel]}))
        .collect();
    let s = &movable.spline;
    serde_json::json!({
        "region": movable.region,
        "surface": movable.nets.kind(),
        "degree_u": s.knots_u.degree,
        "degree_v": s.knots_v.degree,
        "n_ctrl_u": s.n_ctrl_u(),
        "n_ctrl_v": s.n_ctrl_v(),
        "knots_u": s.knots_u.knots,
        "knots_v": s.knots_v.knots,
        "within_limits": within,
        "panels": panels,
    })
}

/// The downwash map of a movable's downwash `w` (per panel).
pub fn field_plot(lattice: &Lattice, movable: &Movable, w: &[f64]) -> Result<String, NonFinite> {
    let title = format!("downwash w [rad], region {}", movable.region);
    let rows: Vec<f64> = movable.basis.rows.iter().map(|r| w[r.panel]).collect();
    region_map(
        &title,
        lattice,
        movable.panels.surface,
        &movable.basis,
        &rows,
    )
}

/// The downwash map of a region: the lifting surface `surface` outlined and each basis row's
/// panel coloured by `row_values` (one per row of `basis`).
pub fn region_map(
    title: &str,
    lattice: &Lattice,
    surface: usize,
    basis: &BasisMatrix,
    row_values: &[f64],
) -> Result<String, NonFinite> {
    let outline: Vec<[[f64; 2]; 4]> = lattice
        .panels
        .iter()
        .filter(|p| p.surface == surface)
        .map(|p| p.corners.map(|c| [c.x, c.y]))
        .collect();
    let patches: Vec<PanelPatch> = basis
        .rows
        .iter()
        .zip(row_values)
        .map(|(r, w)| PanelPatch {
            corners: lattice.panels[r.panel].corners.map(|c| [c.x, c.y]),
            w: *w,
        })
        .collect();
    downwash_map(title, &outline, &patches)
}
