//! Report writers that need no solver: SVG plots, and the check that no written number is NaN
//! or infinite ([`finite`]). (CSV and JSON are written where the data is made, with `csv` and
//! `serde_json`.)
//!
//! `downwash_map`: the downwash on the panels seen from above, as the paper's Fig. 9: span to
//! the right, the flight direction up (x aft points down the page), red for downward downwash
//! (w > 0, trailing edge down), blue for upward, the colour's strength in proportion to |w|.

pub mod finite;
pub mod plot;
pub mod study;
pub mod sweep;

use svg::Document;
use svg::node::element::{Polygon, Text};

/// A panel outline in the x-y plane with its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelPatch {
    pub corners: [[f64; 2]; 4],
    pub w: f64,
}

fn colour(w: f64, scale: f64) -> String {
    let t = if scale > 0.0 {
        (w.abs() / scale).min(1.0)
    } else {
        0.0
    };
    let fade = (255.0 * (1.0 - t)).round() as u8;
    if w >= 0.0 {
        format!("#ff{fade:02x}{fade:02x}")
    } else {
        format!("#{fade:02x}{fade:02x}ff")
    }
}

/// An SVG document of `outline` panels (drawn empty) and `patches` (filled by value).
pub fn downwash_map(title: &str, outline: &[[[f64; 2]; 4]], patches: &[PanelPatch]) -> String {
    let all = outline.iter().chain(patches.iter().map(|p| &p.corners));
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for corners in all.clone() {
        for [x, y] in corners {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
    }
    let (width, height) = (y1 - y0, x1 - x0);
    let scale = 900.0 / width.max(1e-9);
    let margin = 30.0;
    let to_page = |[x, y]: [f64; 2]| (margin + (y - y0) * scale, margin + 20.0 + (x - x0) * scale);
    let points = |corners: &[[f64; 2]; 4]| {
        corners
            .iter()
            .map(|c| {
                let (px, py) = to_page(*c);
                format!("{px:.2},{py:.2}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let w_scale = patches.iter().map(|p| p.w.abs()).fold(0.0, f64::max);
    let mut document = Document::new()
        .set(
            "viewBox",
            (
                0.0,
                0.0,
                2.0 * margin + width * scale,
                2.0 * margin + 40.0 + height * scale,
            ),
        )
        .set("font-family", "sans-serif")
        .add(
            Text::new(format!(
                "{title} (red: downward w > 0, blue: upward; max |w| = {w_scale:.4})"
            ))
            .set("x", margin)
            .set("y", margin)
            .set("font-size", 14),
        );
    for corners in outline {
        document = document.add(
            Polygon::new()
                .set("points", points(corners))
                .set("fill", "none")
                .set("stroke", "#c0c0c0")
                .set("stroke-width", 0.5),
        );
    }
    for patch in patches {
        document = document.add(
            Polygon::new()
                .set("points", points(&patch.corners))
                .set("fill", colour(patch.w, w_scale))
                .set("stroke", "#808080")
                .set("stroke-width", 0.3),
        );
    }
    document.to_string()
}
