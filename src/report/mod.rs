//! Report writers that need no solver: SVG plots ([`plot`], the downwash map below), the check
//! that no written number is NaN or infinite ([`finite`]), and what each command writes to its
//! files or prints as JSON, built from the domain's results: a study's folder ([`optimise`],
//! [`study`]'s figures), GLA's ([`gla`], [`gla_causal`]), a sweep's fronts ([`sweep`]) and
//! its files from its store ([`sweep_output`]),
//! flutter's ([`flutter`]), the gusts' ([`gust`]), a trim's JSON and the envelope's CSV
//! ([`trim`]), a movable's JSON and map ([`movables`]), the modes ([`modes`]), the lattice
//! ([`mesh`]), the oscillatory pressures ([`aero`]) and a CSV's columns as a figure's lines
//! ([`columns`]). [`output`] holds the writing they share; [`folder`] the output folders'
//! manifest and lock.
//!
//! `downwash_map`: the downwash on the panels seen from above, as the paper's Fig. 9, in true
//! proportion: span to the right, the flight direction up (x aft points down the page, so the
//! leading edge is up), red for downward downwash (w > 0, trailing edge down), blue for upward,
//! the colour's strength in proportion to |w|, with axes in metres and the colour scale;
//! `downwash_maps` stacks several over one planform (a layout's roll net and its pull-up net),
//! each with its own colour scale, with the movable region outlined.

pub mod aero;
pub mod columns;
pub mod finite;
pub mod flutter;
pub mod folder;
pub mod gla;
pub mod gla_causal;
pub mod gust;
pub mod mesh;
pub mod modes;
pub mod movables;
pub mod optimise;
pub mod output;
pub mod plot;
pub mod study;
pub mod sweep;
pub mod sweep_output;
pub mod trim;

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

/// A text element.
fn label_at(content: String, (x, y): (f64, f64), size: f64, anchor: &str) -> Text {
    Text::new(content)
        .set("x", x)
        .set("y", y)
        .set("font-size", size)
        .set("text-anchor", anchor.to_string())
}

/// A black line segment.
fn segment((ax, ay): (f64, f64), (bx, by): (f64, f64)) -> svg::node::element::Line {
    svg::node::element::Line::new()
        .set("x1", ax)
        .set("y1", ay)
        .set("x2", bx)
        .set("y2", by)
        .set("stroke", "black")
        .set("stroke-width", 1)
}

/// Where the map's metres go on the page: `y` (span) to the right, `x` (aft) down.
struct Frame {
    left: f64,
    top: f64,
    scale: f64,
    x: [f64; 2],
    y: [f64; 2],
}

impl Frame {
    fn page(&self, [x, y]: [f64; 2]) -> (f64, f64) {
        (
            self.left + (y - self.y[0]) * self.scale,
            self.top + (x - self.x[0]) * self.scale,
        )
    }

    fn width(&self) -> f64 {
        (self.y[1] - self.y[0]) * self.scale
    }

    fn height(&self) -> f64 {
        (self.x[1] - self.x[0]) * self.scale
    }

    /// Span ticks along the bottom, chordwise ticks down the left side, in metres.
    fn axes(&self, mut document: Document) -> Document {
        let base = self.top + self.height() + 10.0;
        document = document.add(segment((self.left, base), (self.left + self.width(), base)));
        let span_ticks = plot::ticks(self.y[0], self.y[1]);
        for (t, label) in span_ticks.iter().zip(plot::tick_labels(&span_ticks)) {
            let (px, _) = self.page([self.x[0], *t]);
            document = document
                .add(segment((px, base), (px, base + 5.0)))
                .add(label_at(label, (px, base + 18.0), 11.0, "middle"));
        }
        let middle = (self.left + 0.5 * self.width(), base + 38.0);
        document = document.add(label_at(
            "y [m] (span, starboard)".into(),
            middle,
            12.0,
            "middle",
        ));
        let side = self.left - 10.0;
        document = document.add(segment((side, self.top), (side, self.top + self.height())));
        let chord_ticks = plot::ticks(self.x[0], self.x[1]);
        for (t, label) in chord_ticks.iter().zip(plot::tick_labels(&chord_ticks)) {
            let (_, py) = self.page([*t, self.y[0]]);
            document = document
                .add(segment((side - 5.0, py), (side, py)))
                .add(label_at(label, (side - 8.0, py + 4.0), 11.0, "end"));
        }
        let centre = self.top + 0.5 * self.height();
        document.add(
            label_at("x [m] (aft)".into(), (14.0, centre), 12.0, "middle")
                .set("transform", format!("rotate(-90 14 {centre})")),
        )
    }
}

/// The diverging colour scale at `(x, top)`: `+w_scale` (red, downward) at the top through 0
/// (white) to `-w_scale` (blue, upward).
fn colour_scale(
    mut document: Document,
    (x, top): (f64, f64),
    height: f64,
    w_scale: f64,
) -> Document {
    use svg::node::element::Rectangle;
    let (width, steps) = (18.0, 21);
    for k in 0..steps {
        let w = w_scale * (1.0 - 2.0 * k as f64 / (steps - 1) as f64);
        document = document.add(
            Rectangle::new()
                .set("x", x)
                .set("y", top + height * k as f64 / steps as f64)
                .set("width", width)
                .set("height", height / steps as f64 + 0.5)
                .set("fill", colour(w, w_scale)),
        );
    }
    let value = plot::label(w_scale);
    let at = |y: f64| (x + width + 4.0, y);
    document
        .add(
            Rectangle::new()
                .set("x", x)
                .set("y", top)
                .set("width", width)
                .set("height", height)
                .set("fill", "none")
                .set("stroke", "black")
                .set("stroke-width", 0.5),
        )
        .add(label_at(format!("+{value}"), at(top + 8.0), 11.0, "start"))
        .add(label_at(
            "0".into(),
            at(top + 0.5 * height + 4.0),
            11.0,
            "start",
        ))
        .add(label_at(
            format!("-{value}"),
            at(top + height),
            11.0,
            "start",
        ))
        .add(label_at(
            "w: red down, blue up".into(),
            (x - 10.0, top + height + 20.0),
            11.0,
            "start",
        ))
}

/// An SVG document of `outline` panels (drawn empty) and `patches` (filled by value), in
/// true proportion, with axes in metres (span `y` along the bottom, `x` aft down the left
/// side) and a diverging colour scale centred on zero. A non-finite corner or value is
/// refused, named by its index.
pub fn downwash_map(
    title: &str,
    outline: &[[[f64; 2]; 4]],
    patches: &[PanelPatch],
) -> Result<String, finite::NonFinite> {
    let pane = MapPane {
        heading: String::new(),
        patches: patches.to_vec(),
    };
    downwash_maps(title, outline, &[], &[pane])
}

/// One map of a figure of several over the same planform: its heading and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPane {
    pub heading: String,
    pub patches: Vec<PanelPatch>,
}

/// Page units between one pane's frame and the next's: its axes below it and the next one's
/// heading above that.
const PANE_GAP: f64 = 90.0;

/// Maps of several downwash distributions over one planform, stacked down the page, each
/// with its heading, its axes and its own colour scale (a roll net's downwash and a pull-up
/// net's differ in size), and `region` (a polygon in `[x, y]`, empty for none) outlined in
/// black on each. Otherwise as [`downwash_map`].
pub fn downwash_maps(
    title: &str,
    outline: &[[[f64; 2]; 4]],
    region: &[[f64; 2]],
    panes: &[MapPane],
) -> Result<String, finite::NonFinite> {
    let corners = |what: &str, k: usize, c: &[[f64; 2]; 4]| {
        finite::check_all(c.iter().flatten().copied(), || {
            format!("{what} {k} corners")
        })
    };
    for (k, c) in outline.iter().enumerate() {
        corners("outline panel", k, c)?;
    }
    finite::check_all(region.iter().flatten().copied(), || {
        "region outline".to_string()
    })?;
    for pane in panes {
        for (k, patch) in pane.patches.iter().enumerate() {
            corners("panel", k, &patch.corners)?;
            if !patch.w.is_finite() {
                return Err(finite::NonFinite {
                    path: format!("panel {k} downwash"),
                    value: patch.w,
                });
            }
        }
    }
    let (mut x, mut y) = (
        [f64::INFINITY, f64::NEG_INFINITY],
        [f64::INFINITY, f64::NEG_INFINITY],
    );
    let every_patch = panes
        .iter()
        .flat_map(|p| p.patches.iter().map(|p| &p.corners));
    for corners in outline.iter().chain(every_patch) {
        for [cx, cy] in corners {
            x = [x[0].min(*cx), x[1].max(*cx)];
            y = [y[0].min(*cy), y[1].max(*cy)];
        }
    }
    let first = Frame {
        left: 70.0,
        top: 50.0,
        scale: 900.0 / (y[1] - y[0]).max(1e-9),
        x,
        y,
    };
    let (right, bottom) = (150.0, 60.0);
    let pitch = first.height() + PANE_GAP;
    let page_w = first.left + first.width() + right;
    let page_h = first.top + first.height() + bottom + pitch * panes.len().saturating_sub(1) as f64;
    let mut document = Document::new()
        .set("viewBox", (0.0, 0.0, page_w, page_h))
        .set("font-family", "sans-serif")
        .add(label_at(
            title.to_string(),
            (first.left, 22.0),
            14.0,
            "start",
        ));
    for (k, pane) in panes.iter().enumerate() {
        let frame = Frame {
            top: first.top + pitch * k as f64,
            ..first
        };
        document = map_pane(document, &frame, outline, region, pane, page_h - bottom);
    }
    Ok(document.to_string())
}

/// One pane of [`downwash_maps`] in `frame`: heading, planform, values, region, axes and
/// colour scale (no taller than the page's `floor`).
fn map_pane(
    mut document: Document,
    frame: &Frame,
    outline: &[[[f64; 2]; 4]],
    region: &[[f64; 2]],
    pane: &MapPane,
    floor: f64,
) -> Document {
    let points = |corners: &mut dyn Iterator<Item = &[f64; 2]>| {
        corners
            .map(|c| {
                let (px, py) = frame.page(*c);
                format!("{px:.2},{py:.2}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    if !pane.heading.is_empty() {
        document = document.add(label_at(
            pane.heading.clone(),
            (frame.left, frame.top - 10.0),
            12.0,
            "start",
        ));
    }
    for corners in outline {
        document = document.add(
            Polygon::new()
                .set("points", points(&mut corners.iter()))
                .set("fill", "none")
                .set("stroke", "#c0c0c0")
                .set("stroke-width", 0.5),
        );
    }
    let w_scale = pane.patches.iter().map(|p| p.w.abs()).fold(0.0, f64::max);
    for patch in &pane.patches {
        document = document.add(
            Polygon::new()
                .set("points", points(&mut patch.corners.iter()))
                .set("fill", colour(patch.w, w_scale))
                .set("stroke", "#808080")
                .set("stroke-width", 0.3),
        );
    }
    if !region.is_empty() {
        document = document.add(
            Polygon::new()
                .set("points", points(&mut region.iter()))
                .set("fill", "none")
                .set("stroke", "black")
                .set("stroke-width", 1.5),
        );
    }
    document = frame.axes(document);
    let bar_height = 160.0_f64.min(floor - frame.top).max(60.0);
    let bar = (frame.left + frame.width() + 40.0, frame.top);
    colour_scale(document, bar, bar_height, w_scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The content of every text element.
    fn texts(svg: &str) -> Vec<String> {
        svg.split("</text>")
            .filter_map(|s| s.rsplit('>').next())
            .map(|t| t.trim().to_string())
            .collect()
    }

    /// The corners of every polygon of an SVG, as page coordinates.
    fn polygons(svg: &str) -> Vec<Vec<[f64; 2]>> {
        svg.split("points=\"")
            .skip(1)
            .map(|rest| {
                rest.split('"')
                    .next()
                    .unwrap_or("")
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        [x.parse().unwrap(), y.parse().unwrap()]
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn stacked_maps_have_each_its_heading_and_colour_scale_and_the_region_on_each() {
        let square = |y: f64| [[0.0, y], [1.0, y], [1.0, y + 1.0], [0.0, y + 1.0]];
        let pane = |heading: &str, w: f64| MapPane {
            heading: heading.to_string(),
            patches: vec![PanelPatch {
                corners: square(0.0),
                w,
            }],
        };
        let region = [[0.5, 0.2], [0.5, 0.8], [1.0, 0.8], [1.0, 0.2]];
        let svg = downwash_maps(
            "fp 8, a case",
            &[square(0.0), square(1.0)],
            &region,
            &[pane("roll (HQ) net", 0.5), pane("pull-up (MLA) net", -0.02)],
        )
        .unwrap();
        let labels = texts(&svg);
        for needle in [
            "roll (HQ) net",
            "pull-up (MLA) net",
            "+0.5",
            "-0.5",
            "+0.02",
            "-0.02",
        ] {
            assert!(
                labels.iter().any(|l| l == needle),
                "no {needle:?} in {labels:?}"
            );
        }
        // The region's outline on both maps, one pane's height plus the gap apart (1 m at
        // 450 page units a metre: the 2 m span fills 900).
        let outlines: Vec<&str> = svg
            .split("<polygon")
            .filter(|p| p.contains("stroke=\"black\""))
            .collect();
        assert_eq!(outlines.len(), 2, "{svg}");
        let all = polygons(&svg);
        let drawn: Vec<&Vec<[f64; 2]>> = all.iter().filter(|p| p.len() == 4).collect();
        let first_corner = |k: usize| drawn[k][0];
        let (upper, lower) = (first_corner(3), first_corner(7));
        assert!(
            (lower[1] - upper[1] - (450.0 + PANE_GAP)).abs() < 1e-6,
            "{upper:?} {lower:?}"
        );
        assert!((upper[1] - (50.0 + 0.5 * 450.0)).abs() < 1e-6, "{upper:?}");
    }

    #[test]
    fn a_downwash_map_has_axes_a_centred_colour_scale_and_true_proportions() {
        // Two square 1 m panels side by side along the span, one down, one up.
        let square = |y: f64| [[0.0, y], [1.0, y], [1.0, y + 1.0], [0.0, y + 1.0]];
        let patches = [
            PanelPatch {
                corners: square(0.0),
                w: 0.25,
            },
            PanelPatch {
                corners: square(1.0),
                w: -0.125,
            },
        ];
        let svg = downwash_map("fp 8, a case", &[square(0.0), square(1.0)], &patches).unwrap();
        for needle in [
            "fp 8, a case",
            "y [m]",
            "x [m]",
            "+0.25",
            "-0.25",
            "red down",
        ] {
            assert!(svg.contains(needle), "no {needle:?}");
        }
        let labels = texts(&svg);
        // Tick labels on both axes (y runs 0..2 m, x 0..1 m), one format to an axis.
        for tick in ["0.0", "1.0", "2.0", "0.2"] {
            assert!(
                labels.iter().any(|t| t == tick),
                "no label {tick} in {labels:?}"
            );
        }
        // True proportion: a square panel is square on the page.
        let panel = &polygons(&svg)[0];
        let (w, h) = (
            (panel[2][0] - panel[0][0]).abs(),
            (panel[1][1] - panel[0][1]).abs(),
        );
        assert!((w - h).abs() < 1e-6 * w, "{w} x {h}");
        // Leading edge up: x = 0 (the leading edge) above x = 1.
        assert!(panel[0][1] < panel[1][1]);
        // The colour scale is centred on zero: white at 0, red above, blue below.
        assert_eq!(colour(0.0, 0.25), "#ffffff");
        assert_eq!(colour(0.25, 0.25), "#ff0000");
        assert_eq!(colour(-0.25, 0.25), "#0000ff");
    }

    #[test]
    fn a_line_plot_has_axes_with_units_ticks_and_a_legend_entry_per_line() {
        let series = |label: &str, k: usize| plot::Series {
            label: label.to_string(),
            points: vec![[0.0, 1.0], [10.0, 3.0 + k as f64]],
            dashed: k == 1,
            markers: true,
            colour: k,
        };
        let svg = plot::line_plot(&plot::Plot {
            title: "fronts at fp 8".into(),
            x_label: "RBM reduction [%]".into(),
            y_label: "M_beta,all [N m]".into(),
            series: vec![series("fp 3, 9.4 kPa", 0), series("fp 8, 12.8 kPa", 1)],
        })
        .unwrap();
        for needle in [
            "fronts at fp 8",
            "RBM reduction [%]",
            "M_beta,all [N m]",
            "fp 3, 9.4 kPa",
            "fp 8, 12.8 kPa",
        ] {
            assert!(svg.contains(needle), "no {needle:?}");
        }
        let labels = texts(&svg);
        for tick in ["0", "10"] {
            assert!(
                labels.iter().any(|t| t == tick),
                "no tick {tick} in {labels:?}"
            );
        }
    }

    #[test]
    fn a_non_finite_number_is_refused_naming_where_it_is() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let mut patches = vec![
            PanelPatch {
                corners: square,
                w: 0.1,
            };
            3
        ];
        patches[2].w = f64::NAN;
        let found = downwash_map("fp 1", &[square], &patches).unwrap_err();
        assert_eq!(found.path, "panel 2 downwash");
        patches[2].w = 0.1;
        patches[1].corners[3][1] = f64::INFINITY;
        let found = downwash_map("fp 1", &[square], &patches).unwrap_err();
        assert_eq!(
            (found.path.as_str(), found.value),
            ("panel 1 corners[7]", f64::INFINITY)
        );
        let found = plot::line_plot(&plot::Plot {
            title: "fp 1".into(),
            x_label: "y [m]".into(),
            y_label: "lift [N/m]".into(),
            series: vec![plot::Series {
                label: "fp 1 total".into(),
                points: vec![[0.0, 1.0], [1.0, f64::NEG_INFINITY]],
                dashed: false,
                markers: false,
                colour: 0,
            }],
        })
        .unwrap_err();
        assert_eq!(found.path, "series \"fp 1 total\" point 1 y");
    }
}
