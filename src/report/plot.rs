//! Line plots as SVG: axes with units and tick labels, a title, and a legend entry for every
//! line (span loads, centres of pressure, control effectiveness, Pareto fronts).

use svg::Document;
use svg::node::element::{Circle, Line, Polyline, Rectangle, Text};

/// One line of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<[f64; 2]>,
    pub dashed: bool,
    pub markers: bool,
    /// Index into the colour cycle (series of one case share a colour).
    pub colour: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    pub title: String,
    /// With units: `"y [m]"`.
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

const COLOURS: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
];
const WIDTH: f64 = 720.0;
const HEIGHT: f64 = 440.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 200.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 60.0;

/// About five round tick values covering `[lo, hi]`.
pub(crate) fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-300);
    let raw = span / 5.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// One value alone (a colour scale's end): scientific at 1e5 and above or below 1e-3, else
/// fixed to four decimals with trailing zeros dropped.
pub(crate) fn label(value: f64) -> String {
    if value != 0.0 && (value.abs() >= 1e5 || value.abs() < 1e-3) {
        format!("{value:.1e}")
    } else {
        let text = format!("{value:.4}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The labels of one axis's ticks, all in one format, so that a reader compares like with
/// like: scientific (`5.0e4`, `1.0e5`) where any tick is at least 1e5 or below 1e-3 in
/// magnitude, else fixed; and in either format with the fewest decimals, shared by all, that
/// tell every tick apart and show each to four significant decimals.
pub(crate) fn tick_labels(ticks: &[f64]) -> Vec<String> {
    let scientific = ticks
        .iter()
        .any(|v| *v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3));
    let format = |v: f64, decimals: usize| {
        if scientific {
            format!("{v:.decimals$e}")
        } else {
            format!("{v:.decimals$}")
        }
    };
    let exact = |v: f64, decimals: usize| {
        let text = format(v, decimals);
        let back: f64 = text.parse().unwrap_or(f64::NAN);
        (back - v).abs() <= 1e-9 * v.abs().max(1e-300)
    };
    let decimals = (if scientific { 1 } else { 0 }..=4)
        .find(|&d| {
            let labels: Vec<String> = ticks.iter().map(|v| format(*v, d)).collect();
            let distinct = labels
                .iter()
                .enumerate()
                .all(|(k, l)| !labels[..k].contains(l));
            distinct && ticks.iter().all(|v| exact(*v, d))
        })
        .unwrap_or(4);
    ticks.iter().map(|v| format(*v, decimals)).collect()
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

/// The most characters of a title line: about 600 of the page's 720 units at 15 units a letter.
const TITLE_CHARS: usize = 80;
const TITLE_LINE: f64 = 18.0;

/// The title in lines of at most [`TITLE_CHARS`] characters, broken between words.
fn title_lines(title: &str) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in title.split_whitespace() {
        match lines.last_mut() {
            Some(line) if line.len() + 1 + word.len() <= TITLE_CHARS => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

fn text(content: &str, x: f64, y: f64, size: f64, anchor: &str) -> Text {
    Text::new(content)
        .set("x", x)
        .set("y", y)
        .set("font-size", size)
        .set("text-anchor", anchor)
}

/// Ticks, grid lines and axis labels of the plot area `[x0, x1] x [y0, y1]`.
fn axes(mut doc: Document, plot: &Plot, [x0, x1, y0, y1]: [f64; 4]) -> Document {
    let (w, h) = (WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM);
    let px = |x: f64| LEFT + (x - x0) / (x1 - x0) * w;
    let py = |y: f64| TOP + (y1 - y) / (y1 - y0) * h;
    let x_ticks = ticks(x0, x1);
    for (t, label) in x_ticks.iter().copied().zip(tick_labels(&x_ticks)) {
        doc = doc
            .add(
                Line::new()
                    .set("x1", px(t))
                    .set("x2", px(t))
                    .set("y1", TOP + h)
                    .set("y2", TOP + h + 5.0)
                    .set("stroke", "#000"),
            )
            .add(text(&label, px(t), TOP + h + 18.0, 11.0, "middle"));
    }
    let y_ticks = ticks(y0, y1);
    for (t, label) in y_ticks.iter().copied().zip(tick_labels(&y_ticks)) {
        doc = doc
            .add(
                Line::new()
                    .set("x1", LEFT - 5.0)
                    .set("x2", LEFT)
                    .set("y1", py(t))
                    .set("y2", py(t))
                    .set("stroke", "#000"),
            )
            .add(
                Line::new()
                    .set("x1", LEFT)
                    .set("x2", LEFT + w)
                    .set("y1", py(t))
                    .set("y2", py(t))
                    .set("stroke", "#e0e0e0"),
            )
            .add(text(&label, LEFT - 8.0, py(t) + 4.0, 11.0, "end"));
    }
    doc = doc
        .add(text(
            &plot.x_label,
            LEFT + w / 2.0,
            HEIGHT - 15.0,
            13.0,
            "middle",
        ))
        .add(text(&plot.y_label, 0.0, 0.0, 13.0, "middle").set(
            "transform",
            format!("translate(18,{}) rotate(-90)", TOP + h / 2.0),
        ));
    doc
}

/// The plot as an SVG document, or the first non-finite coordinate of its series (a line
/// through NaN would be drawn as nothing, silently).
pub fn line_plot(plot: &Plot) -> Result<String, super::finite::NonFinite> {
    for series in &plot.series {
        for (k, point) in series.points.iter().enumerate() {
            for (axis, value) in ["x", "y"].into_iter().zip(point) {
                if !value.is_finite() {
                    return Err(super::finite::NonFinite {
                        path: format!("series \"{}\" point {k} {axis}", series.label),
                        value: *value,
                    });
                }
            }
        }
    }
    let all = plot.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = range(all.clone().map(|p| p[0]));
    let (y0, y1) = range(all.map(|p| p[1]));
    let (w, h) = (WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM);
    let px = |x: f64| LEFT + (x - x0) / (x1 - x0) * w;
    let py = |y: f64| TOP + (y1 - y) / (y1 - y0) * h;
    // A title of several lines grows the page upwards, above the plot's fixed frame.
    let lines = title_lines(&plot.title);
    let above = TITLE_LINE * lines.len().saturating_sub(1) as f64;
    let mut doc = Document::new()
        .set("viewBox", (0.0, -above, WIDTH, HEIGHT + above))
        .set("font-family", "sans-serif");
    for (k, line) in lines.iter().enumerate() {
        let y = 22.0 - above + TITLE_LINE * k as f64;
        doc = doc.add(text(line, WIDTH / 2.0, y, 15.0, "middle"));
    }
    doc = doc.add(
        Rectangle::new()
            .set("x", LEFT)
            .set("y", TOP)
            .set("width", w)
            .set("height", h)
            .set("fill", "none")
            .set("stroke", "#000"),
    );
    doc = axes(doc, plot, [x0, x1, y0, y1]);
    for (k, series) in plot.series.iter().enumerate() {
        let colour = COLOURS[series.colour % COLOURS.len()];
        let points: Vec<String> = series
            .points
            .iter()
            .map(|p| format!("{:.2},{:.2}", px(p[0]), py(p[1])))
            .collect();
        let mut line = Polyline::new()
            .set("points", points.join(" "))
            .set("fill", "none")
            .set("stroke", colour)
            .set("stroke-width", 1.5);
        if series.dashed {
            line = line.set("stroke-dasharray", "6,4");
        }
        doc = doc.add(line);
        if series.markers {
            for p in &series.points {
                doc = doc.add(
                    Circle::new()
                        .set("cx", px(p[0]))
                        .set("cy", py(p[1]))
                        .set("r", 2.5)
                        .set("fill", colour),
                );
            }
        }
        let ly = TOP + 10.0 + 18.0 * k as f64;
        let mut key = Line::new()
            .set("x1", LEFT + w + 12.0)
            .set("x2", LEFT + w + 40.0)
            .set("y1", ly)
            .set("y2", ly)
            .set("stroke", colour)
            .set("stroke-width", 1.5);
        if series.dashed {
            key = key.set("stroke-dasharray", "6,4");
        }
        doc = doc.add(key).add(text(
            &series.label,
            LEFT + w + 46.0,
            ly + 4.0,
            11.0,
            "start",
        ));
    }
    Ok(doc.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_axis_has_one_tick_format() {
        // A hinge-moment axis from 0 to 1.6e5 N m: 50000 beside 1.0e5 was the mixed format.
        assert_eq!(
            tick_labels(&ticks(0.0, 1.6e5)),
            ["0.0e0", "5.0e4", "1.0e5", "1.5e5"]
        );
        assert_eq!(
            tick_labels(&ticks(0.0, 2.0)),
            ["0.0", "0.5", "1.0", "1.5", "2.0"]
        );
        assert_eq!(tick_labels(&ticks(-20.0, 10.0)), ["-20", "-10", "0", "10"]);
        assert_eq!(
            tick_labels(&[1.0e5, 1.25e5, 1.5e5]),
            ["1.00e5", "1.25e5", "1.50e5"]
        );
        assert_eq!(
            tick_labels(&[0.0, 0.0005, 0.001]),
            ["0.0e0", "5.0e-4", "1.0e-3"]
        );
    }
}
