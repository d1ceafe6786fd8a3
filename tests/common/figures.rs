//! What a reader needs from every figure (issue 11, item 7; issue 36), read back from the SVG
//! text as a reader's viewer would draw it: a title naming the flight point or case and the
//! units, axes with units and tick labels, a legend key for every line, and for a downwash map
//! (or several stacked) a colour scale centred on zero for each and metres of equal length along
//! both axes with the leading edge up.

/// One `<text>` element: its attributes and content.
struct Label {
    anchor: String,
    size: f64,
    x: f64,
    y: f64,
    content: String,
}

fn attribute(element: &str, name: &str) -> Option<String> {
    let start = element.find(&format!(" {name}=\""))? + name.len() + 3;
    let end = element[start..].find('"')? + start;
    Some(element[start..end].to_string())
}

fn labels(svg: &str) -> Vec<Label> {
    svg.split("<text")
        .skip(1)
        .filter_map(|rest| {
            let (open, after) = rest.split_once('>')?;
            let content = after.split("</text>").next()?.trim().to_string();
            Some(Label {
                anchor: attribute(open, "text-anchor").unwrap_or_default(),
                size: attribute(open, "font-size")?.parse().ok()?,
                x: attribute(open, "x")?.parse().ok()?,
                y: attribute(open, "y")?.parse().ok()?,
                content,
            })
        })
        .collect()
}

/// The content of every `<text>` of `svg`, trimmed, in document order.
pub fn texts(svg: &str) -> Vec<String> {
    labels(svg).into_iter().map(|l| l.content).collect()
}

/// Every opening tag of `element` (`"<polyline"`), attributes included.
fn tags<'a>(svg: &'a str, element: &str) -> Vec<&'a str> {
    svg.match_indices(element)
        .filter_map(|(at, _)| svg[at..].split_once('>').map(|(tag, _)| tag))
        .filter(|tag| tag[element.len()..].starts_with(' '))
        .collect()
}

fn number(text: &str) -> Option<f64> {
    text.trim_start_matches('+').parse().ok()
}

/// The title: the large text, in one or more lines, joined by spaces.
pub fn title(svg: &str) -> String {
    title_of(&labels(svg))
}

fn title_of(labels: &[Label]) -> String {
    labels
        .iter()
        .filter(|l| l.size >= 14.0)
        .map(|l| l.content.as_str())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Panics, naming the figure, unless `svg` has everything a reader needs.
pub fn assert_trustworthy_figure(name: &str, svg: &str) {
    assert!(
        svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
        "{name}: not an SVG document"
    );
    let labels = labels(svg);
    let title = title_of(&labels);
    assert!(
        ["flight point", "fp ", "region"]
            .iter()
            .any(|case| title.contains(case)),
        "{name}: the title {title:?} names no flight point or case"
    );
    assert!(
        title.contains('[') && title.contains(']'),
        "{name}: the title {title:?} gives no units"
    );
    let with_units = labels
        .iter()
        .filter(|l| l.content.contains('[') && l.content.contains(']'))
        .count();
    assert!(
        with_units >= 2,
        "{name}: {with_units} axis labels with units"
    );
    let ticks = labels
        .iter()
        .filter(|l| number(&l.content).is_some())
        .count();
    assert!(ticks >= 4, "{name}: {ticks} tick labels");
    for text in ["NaN", "inf"] {
        assert!(!svg.contains(text), "{name}: holds {text}");
    }
    if svg.contains("<polyline") {
        assert_every_line_has_a_legend_key(name, svg, &labels);
    }
    if tags(svg, "<polygon")
        .iter()
        .any(|tag| attribute(tag, "fill").is_some_and(|fill| fill != "none"))
    {
        assert_a_true_map(name, &labels);
    }
}

/// A legend key is a short `<line>` drawn with the line's stroke and dash pattern, and there is
/// one legend text per line.
fn assert_every_line_has_a_legend_key(name: &str, svg: &str, labels: &[Label]) {
    let keys = tags(svg, "<line");
    let lines = tags(svg, "<polyline");
    for line in &lines {
        let style = (
            attribute(line, "stroke"),
            attribute(line, "stroke-dasharray"),
        );
        assert!(
            keys.iter()
                .any(|key| (attribute(key, "stroke"), attribute(key, "stroke-dasharray")) == style),
            "{name}: a line drawn {style:?} has no legend key"
        );
    }
    let legend_texts = labels.iter().filter(|l| l.anchor == "start").count();
    assert!(
        legend_texts >= lines.len(),
        "{name}: {} lines, {legend_texts} legend entries",
        lines.len()
    );
}

/// A downwash map (or several, stacked): `y [m]` along the bottom and `x [m]` down the side
/// with equal metres, the leading edge (small x) up, and for each map a colour scale
/// `+a, 0, -a`.
fn assert_a_true_map(name: &str, labels: &[Label]) {
    let axis = |unit: &str| {
        assert!(
            labels.iter().any(|l| l.content.starts_with(unit)),
            "{name}: no axis {unit}"
        );
    };
    axis("y [m]");
    axis("x [m]");
    let span_ticks: Vec<(f64, f64)> = labels
        .iter()
        .filter(|l| l.anchor == "middle")
        .filter_map(|l| Some((number(&l.content)?, l.x)))
        .collect();
    let aft_ticks: Vec<(f64, f64)> = labels
        .iter()
        .filter(|l| l.anchor == "end")
        .filter_map(|l| Some((number(&l.content)?, l.y)))
        .collect();
    // A figure of several maps repeats its axes on each: the first map's ticks are the first
    // run of rising values.
    let page_per_metre = |ticks: &[(f64, f64)], what: &str| {
        let run = 1 + ticks.windows(2).take_while(|w| w[1].0 > w[0].0).count();
        let ticks = &ticks[..run.min(ticks.len())];
        assert!(ticks.len() >= 2, "{name}: {} {what} ticks", ticks.len());
        let (first, last) = (ticks.first().unwrap(), ticks.last().unwrap());
        (last.1 - first.1) / (last.0 - first.0)
    };
    let (across, down) = (
        page_per_metre(&span_ticks, "span"),
        page_per_metre(&aft_ticks, "chordwise"),
    );
    assert!(
        down > 0.0,
        "{name}: x aft must run down the page (leading edge up)"
    );
    assert!(
        (across - down).abs() <= 1e-6 * across.abs(),
        "{name}: not in true proportion: {across} vs {down} page units per metre"
    );
    let scale: Vec<f64> = labels
        .iter()
        .filter(|l| l.anchor == "start")
        .filter_map(|l| number(&l.content))
        .collect();
    assert!(
        !scale.is_empty()
            && scale.len().is_multiple_of(3)
            && scale
                .chunks(3)
                .all(|s| s[1] == 0.0 && s[0] == -s[2] && s[0] >= 0.0),
        "{name}: the colour scales {scale:?} are not each centred on zero"
    );
    assert!(
        labels.iter().any(|l| l.content.contains("red down")),
        "{name}: the colour scale says nothing of its sign"
    );
}
