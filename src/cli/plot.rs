//! `downwash plot`: columns of a CSV as lines of an SVG figure, for a study that spans several
//! runs (the guide's figure of the causal controller against the vane's position comes from
//! `sweeps/vane_study.sh`, which gathers its runs' `causal.csv` rows into one table).
//!
//! Every `--y` column is one line over the `--x` column, its points sorted by x; an empty cell
//! leaves its point out (a run that did not solve), and anything else that is not a finite
//! number is an input error naming the file, the line and the column. The figure is
//! [`crate::report::plot::line_plot`]'s, like every other figure of downwash.

use crate::report::columns::read_columns;
use crate::report::plot::{Plot, Series, line_plot};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// A CSV with a header row.
    pub csv: PathBuf,
    /// The column on the x axis.
    #[arg(long)]
    pub x: String,
    /// The columns drawn as lines, comma-separated; `COLUMN=LABEL` names a line in the legend.
    #[arg(long, value_delimiter = ',', required = true)]
    pub y: Vec<String>,
    /// The figure's title (say the flight point and the case).
    #[arg(long)]
    pub title: String,
    /// The x axis's label, with units (default: the column's name).
    #[arg(long)]
    pub x_label: Option<String>,
    /// The y axis's label, with units (default: the first line's column).
    #[arg(long)]
    pub y_label: Option<String>,
    /// The SVG file to write.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: &PlotArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let lines: Vec<(&str, &str)> = args
        .y
        .iter()
        .map(|spec| spec.split_once('=').unwrap_or((spec, spec)))
        .collect();
    let columns: Vec<&str> = lines.iter().map(|(column, _)| *column).collect();
    super::output_path(&args.out, "--out")?;
    let table = read_columns(super::open_csv(&args.csv)?, &args.x, &columns)?;
    let series = lines
        .iter()
        .zip(table)
        .enumerate()
        .map(|(colour, ((_, label), mut points))| {
            points.sort_by(|a, b| a[0].total_cmp(&b[0]));
            Series {
                label: label.to_string(),
                points,
                dashed: false,
                markers: true,
                colour,
            }
        })
        .collect();
    let plot = Plot {
        title: args.title.clone(),
        x_label: args.x_label.clone().unwrap_or_else(|| args.x.clone()),
        y_label: args
            .y_label
            .clone()
            .unwrap_or_else(|| columns[0].to_string()),
        series,
    };
    let svg = line_plot(&plot).map_err(super::not_written(args.out.display()))?;
    std::fs::write(&args.out, svg)
        .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", args.out.display()))?;
    writeln!(out, "wrote {}", args.out.display())?;
    Ok(())
}
