//! What `downwash gust --out` writes ([`crate::gust::cases`]): a CSV per gust (every channel,
//! 1 g included for the tip and the sections), `peaks.csv`, and two figures: the history of the
//! root bending moment (the load factor without a structure) in four gusts, and its peak
//! against the gust gradient.

use super::output::not_written;
use super::plot::{Plot, Series, line_plot};
use crate::gust::cases::{GustCase, GustJson};
use crate::gust::response::{DN_Z, LIFT_N, PITCH_DEG, SECTIONS, TIP_M};

/// Every file as `(name, content)`, in the order written: a CSV per gust, `peaks.csv`, the
/// figures.
pub fn files(json: &GustJson, has_sections: bool) -> anyhow::Result<Vec<(String, String)>> {
    let mut files = histories(json)?;
    files.push(("peaks.csv".into(), peaks_csv(json)?));
    files.extend(figures(json, has_sections)?);
    Ok(files)
}

/// A CSV per gust: every channel, 1 g included for the tip and the sections.
fn histories(json: &GustJson) -> anyhow::Result<Vec<(String, String)>> {
    let mut files = Vec::new();
    let one_g = json.one_g.as_ref();
    let n_stations = json
        .gusts
        .first()
        .map_or(0, |c| (c.history.channels.len() - SECTIONS) / 3);
    for c in &json.gusts {
        let mut writer = csv::Writer::from_writer(Vec::new());
        let mut header = vec![
            "time_s".to_string(),
            "dn_z".into(),
            "pitch_deg".into(),
            "tip_deflection_m".into(),
            "dlift_n".into(),
        ];
        for s in 0..n_stations {
            header.extend(["fz_n", "mx_nm", "my_nm"].map(|k| format!("{k}_{s:02}")));
        }
        writer.write_record(&header)?;
        let tip_1g = one_g.map_or(0.0, |g| g.tip_deflection_m);
        for t in 0..c.written {
            let h = &c.history.channels;
            let mut record = vec![
                format!("{:.6e}", c.history.time_s[t]),
                format!("{:.6e}", h[DN_Z][t]),
                format!("{:.6e}", h[PITCH_DEG][t]),
                format!("{:.6e}", h[TIP_M][t] + tip_1g),
                format!("{:.6e}", h[LIFT_N][t]),
            ];
            let section_1g = |s: usize| {
                one_g
                    .and_then(|g| g.sections.get(s))
                    .copied()
                    .unwrap_or(0.0)
            };
            record.extend(
                (0..3 * n_stations).map(|s| format!("{:.6e}", h[SECTIONS + s][t] + section_1g(s))),
            );
            writer.write_record(&record)?;
        }
        files.push((
            case_file(c.gradient_m, c.sign),
            String::from_utf8(writer.into_inner()?)?,
        ));
    }
    Ok(files)
}

/// `peaks.csv`: one row per gust.
fn peaks_csv(json: &GustJson) -> anyhow::Result<String> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record([
        "gradient_m",
        "sign",
        "u_ds_m_s",
        "u_ds_eas_m_s",
        "peak_dn_z",
        "peak_pitch_deg",
        "peak_rbm_nm",
        "peak_tip_deflection_m",
        "history",
    ])?;
    for c in &json.gusts {
        let optional = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6e}"));
        writer.write_record([
            format!("{}", c.gradient_m),
            format!("{}", c.sign as i32),
            format!("{:.6e}", c.u_ds_m_s),
            format!("{:.6e}", c.u_ds_eas_m_s),
            format!("{:.6e}", c.peak_dn_z),
            format!("{:.6e}", c.peak_pitch_deg),
            optional(c.peak_rbm_nm),
            optional(c.peak_tip_deflection_m),
            case_file(c.gradient_m, c.sign),
        ])?;
    }
    Ok(String::from_utf8(writer.into_inner()?)?)
}

/// The history figure of four gusts and the peak figure.
fn figures(json: &GustJson, has_sections: bool) -> anyhow::Result<Vec<(String, String)>> {
    let one_g = json.one_g.as_ref();
    let mut files = Vec::new();
    let (channel, label, offset) = if has_sections {
        (
            "rbm",
            "root bending moment [N m]",
            one_g.map_or(0.0, |g| g.rbm_nm),
        )
    } else {
        ("dn_z", "load factor increment [-]", 0.0)
    };
    let history = |c: &GustCase| -> Vec<[f64; 2]> {
        let values = if has_sections {
            &c.history.channels[SECTIONS + 1]
        } else {
            &c.history.channels[DN_Z]
        };
        (0..c.written)
            .map(|t| [c.history.time_s[t], values[t] + offset])
            .collect()
    };
    // The shortest, a middle and the longest gradient, and the critical one: four colours.
    let shown: Vec<f64> = {
        let mut h: Vec<f64> = json.gusts.iter().map(|c| c.gradient_m).collect();
        h.dedup();
        let mut pick = vec![
            h[0],
            h[h.len() / 2],
            h[h.len() - 1],
            json.critical.gradient_m,
        ];
        pick.sort_by(f64::total_cmp);
        pick.dedup();
        pick
    };
    let series: Vec<Series> = json
        .gusts
        .iter()
        .filter(|c| shown.contains(&c.gradient_m))
        .enumerate()
        .map(|(i, c)| Series {
            label: format!(
                "H {} m {}",
                c.gradient_m,
                if c.sign > 0.0 { "up" } else { "down" }
            ),
            points: history(c),
            dashed: c.sign < 0.0,
            markers: false,
            colour: i / 2,
        })
        .collect();
    let svg = line_plot(&Plot {
        title: format!(
            "{label} in CS-25 gusts, flight point {} ({}, 1 g included)",
            json.flight_point, json.freedom
        ),
        x_label: "time [s]".into(),
        y_label: label.into(),
        series,
    })
    .map_err(not_written("the history figure"))?;
    files.push((format!("{channel}_history.svg"), svg));
    let peaks = |sign: f64| Series {
        label: if sign > 0.0 {
            "up gusts".into()
        } else {
            "down gusts".into()
        },
        points: json
            .gusts
            .iter()
            .filter(|c| c.sign == sign)
            .map(|c| {
                [
                    c.gradient_m,
                    if has_sections {
                        c.peak_rbm_nm.unwrap_or(0.0)
                    } else {
                        c.peak_dn_z
                    },
                ]
            })
            .collect(),
        dashed: sign < 0.0,
        markers: true,
        colour: usize::from(sign < 0.0),
    };
    let svg = line_plot(&Plot {
        title: format!(
            "peak {label} against the gust gradient H [m], flight point {}",
            json.flight_point
        ),
        x_label: "gradient H [m]".into(),
        y_label: label.into(),
        series: vec![peaks(1.0), peaks(-1.0)],
    })
    .map_err(not_written("the peak figure"))?;
    files.push((format!("peak_{channel}.svg"), svg));
    Ok(files)
}

fn case_file(gradient_m: f64, sign: f64) -> String {
    format!(
        "gust_h{gradient_m}_{}.csv",
        if sign > 0.0 { "up" } else { "down" }
    )
}
