//! The figure of a sweep: the front of RBM reduction against total hinge moment of every flight
//! point, over all the regions solved exactly (the rows of `pareto.csv`).

use super::finite::NonFinite;
use super::plot::{Plot, Series, line_plot};
use crate::sweep::execute::Row;

/// `figures/pareto_fronts.svg` of a sweep's Pareto rows, `None` when there are none, or the
/// first non-finite number among them.
pub fn fronts(front: &[&Row]) -> Result<Option<String>, NonFinite> {
    let mut points: Vec<usize> = front.iter().map(|r| r.flight_point).collect();
    points.sort_unstable();
    points.dedup();
    let series: Vec<Series> = points
        .iter()
        .enumerate()
        .map(|(k, &n)| {
            let mut line: Vec<[f64; 2]> = front
                .iter()
                .filter(|r| r.flight_point == n)
                .filter_map(|r| Some([r.rbm_reduction_pct?, r.hinge_all_nm?]))
                .collect();
            line.sort_by(|a, b| a[0].total_cmp(&b[0]));
            let q = front
                .iter()
                .find(|r| r.flight_point == n)
                .map_or(0.0, |r| r.q_pa / 1000.0);
            Series {
                label: format!("fp {n}, {q:.1} kPa"),
                points: line,
                dashed: false,
                markers: true,
                colour: k,
            }
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    if series.is_empty() {
        return Ok(None);
    }
    line_plot(&Plot {
        title: format!(
            "Sweep: non-dominated layouts, RBM reduction [%] against hinge moment M_beta,all [N m], flight points {}",
            points
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        x_label: "RBM reduction [%]".into(),
        y_label: "M_beta,all [N m]".into(),
        series,
    })
    .map(Some)
    .map_err(|found| found.within("pareto_fronts.svg"))
}
