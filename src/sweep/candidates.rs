//! The candidate regions of a sweep (DESIGN.md §1): every combination of a grid, or a Latin
//! hypercube, over the region parameters `(y1, y2, c_mov, dy_cp)` of paper Table 3, in a fixed
//! order; and the deterministic share of them that one shard of a sharded run takes.
//!
//! Decisions where the issue is silent:
//! - An axis is a single value, a list of values, or `{min, max, n}` (n evenly spaced values,
//!   ends included). A Latin hypercube takes single values or `{min, max}` ranges only: it
//!   samples each range in `count` equal strata, one sample per stratum, in a random order per
//!   axis (McKay, Beckman and Conover, 1979), from a PCG stream seeded by `seed`.
//! - Combinations that are not a region (`y2 <= y1`, for instance) are left out, and counted:
//!   the sweep reports how many.
//! - Shard `i` of `N` takes the candidates whose index is `i` modulo `N`: every shard gets a
//!   share of every part of the design space, and the shards together are the whole sweep.

use crate::model::InputError;
use crate::movables::Region;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use serde::Deserialize;

/// One parameter's values.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Axis {
    Value(f64),
    List(Vec<f64>),
    Range(RangeAxis),
}

#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RangeAxis {
    pub min: f64,
    pub max: f64,
    /// Values on a grid (ends included); not used by a Latin hypercube.
    #[serde(default)]
    pub n: Option<usize>,
}

/// `[regions]` of a sweep spec.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RegionSpace {
    /// `"grid"` (the default) or `"latin_hypercube"`.
    #[serde(default = "grid")]
    pub sampling: String,
    pub y1: Axis,
    pub y2: Axis,
    pub c_mov: Axis,
    pub dy_cp: Axis,
    /// Latin hypercube: the number of samples.
    #[serde(default)]
    pub count: Option<usize>,
    /// Latin hypercube: the seed of the sample.
    #[serde(default)]
    pub seed: Option<u64>,
}

fn grid() -> String {
    "grid".to_string()
}

/// The candidates of a region space, in order, and how many combinations were not regions.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidates {
    pub regions: Vec<Region>,
    pub left_out: usize,
}

const NAMES: [&str; 4] = ["y1", "y2", "c_mov", "dy_cp"];

/// The most candidate regions a spec may ask for (32 bytes each before anything is screened).
pub const MAX_CANDIDATES: usize = 10_000_000;

fn too_many(source: &str, key: &str, count: impl std::fmt::Display) -> InputError {
    InputError::new(
        source,
        key,
        count,
        format!(
            "more than {MAX_CANDIDATES} candidate regions: narrow the ranges or sample a Latin hypercube"
        ),
    )
}

impl RegionSpace {
    fn axes(&self) -> [&Axis; 4] {
        [&self.y1, &self.y2, &self.c_mov, &self.dy_cp]
    }

    /// Every candidate region, or an error naming `source` and the key at fault.
    pub fn candidates(&self, source: &str) -> Result<Candidates, InputError> {
        let points = match self.sampling.as_str() {
            "grid" => self.grid_points(source)?,
            "latin_hypercube" => self.hypercube_points(source)?,
            other => {
                return Err(InputError::new(
                    source,
                    "regions.sampling",
                    format!("\"{other}\""),
                    "expected \"grid\" or \"latin_hypercube\"",
                ));
            }
        };
        let total = points.len();
        let regions: Vec<Region> = points
            .into_iter()
            .map(|[y1, y2, c_mov, dy_cp]| Region {
                y1,
                y2,
                c_mov,
                dy_cp,
            })
            .filter(|r| r.validate().is_ok())
            .collect();
        if regions.is_empty() {
            return Err(InputError::new(
                source,
                "regions",
                format!("{total} combinations"),
                "none of them is a region (0 <= y1 < y2 <= 1, 0 < c_mov < 1, dy_cp > 0)",
            ));
        }
        Ok(Candidates {
            left_out: total - regions.len(),
            regions,
        })
    }

    fn grid_points(&self, source: &str) -> Result<Vec<[f64; 4]>, InputError> {
        if self.count.is_some() || self.seed.is_some() {
            let key = if self.count.is_some() {
                "count"
            } else {
                "seed"
            };
            return Err(InputError::new(
                source,
                format!("regions.{key}"),
                "(set)",
                "belongs to sampling = \"latin_hypercube\"",
            ));
        }
        let values: Vec<Vec<f64>> = self
            .axes()
            .iter()
            .zip(NAMES)
            .map(|(axis, name)| grid_values(axis, source, name))
            .collect::<Result<_, _>>()?;
        let combinations = values
            .iter()
            .try_fold(1_usize, |n, axis| n.checked_mul(axis.len()))
            .filter(|&n| n <= MAX_CANDIDATES);
        if combinations.is_none() {
            let sizes: Vec<String> = values.iter().map(|v| v.len().to_string()).collect();
            return Err(too_many(
                source,
                "regions",
                format!("{} combinations", sizes.join(" x ")),
            ));
        }
        let mut points = vec![[0.0; 4]];
        for (d, axis) in values.iter().enumerate() {
            points = points
                .iter()
                .flat_map(|p| {
                    axis.iter().map(move |v| {
                        let mut q = *p;
                        q[d] = *v;
                        q
                    })
                })
                .collect();
        }
        Ok(points)
    }

    fn hypercube_points(&self, source: &str) -> Result<Vec<[f64; 4]>, InputError> {
        let count = match self.count {
            Some(n) if n > MAX_CANDIDATES => return Err(too_many(source, "regions.count", n)),
            Some(n) if n > 0 => n,
            _ => {
                return Err(InputError::new(
                    source,
                    "regions.count",
                    self.count
                        .map_or("(missing)".to_string(), |n| n.to_string()),
                    "a Latin hypercube needs a positive number of samples",
                ));
            }
        };
        let mut rng = rand_pcg::Pcg64::seed_from_u64(self.seed.unwrap_or(0));
        let mut points = vec![[0.0; 4]; count];
        for (d, (axis, name)) in self.axes().iter().zip(NAMES).enumerate() {
            let (min, max) = match axis {
                Axis::Value(v) => {
                    let v = finite(*v, source, &format!("regions.{name}"))?;
                    (v, v)
                }
                Axis::Range(RangeAxis { min, max, n: None }) => {
                    check_range(*min, *max, source, name)?;
                    (*min, *max)
                }
                _ => {
                    return Err(InputError::new(
                        source,
                        format!("regions.{name}"),
                        "(a list or a range with n)",
                        "a Latin hypercube samples a value or a {min, max} range",
                    ));
                }
            };
            let mut strata: Vec<usize> = (0..count).collect();
            strata.shuffle(&mut rng);
            for (point, stratum) in points.iter_mut().zip(strata) {
                let u: f64 = rand::Rng::random(&mut rng);
                point[d] = min + (max - min) * (stratum as f64 + u) / count as f64;
            }
        }
        Ok(points)
    }
}

fn check_range(min: f64, max: f64, source: &str, name: &str) -> Result<(), InputError> {
    if min.is_finite() && max.is_finite() && min <= max {
        Ok(())
    } else {
        Err(InputError::new(
            source,
            format!("regions.{name}"),
            format!("{{min = {min}, max = {max}}}"),
            "needs finite min <= max",
        ))
    }
}

/// A single value or a list's entry must be a finite number.
fn finite(value: f64, source: &str, key: &str) -> Result<f64, InputError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(InputError::new(
            source,
            key,
            value,
            "must be a finite number",
        ))
    }
}

fn grid_values(axis: &Axis, source: &str, name: &str) -> Result<Vec<f64>, InputError> {
    let key = format!("regions.{name}");
    match axis {
        Axis::Value(v) => Ok(vec![finite(*v, source, &key)?]),
        Axis::List(list) if list.is_empty() => {
            Err(InputError::new(source, key, "[]", "lists no value"))
        }
        Axis::List(list) => list.iter().map(|v| finite(*v, source, &key)).collect(),
        Axis::Range(RangeAxis { min, max, n }) => {
            check_range(*min, *max, source, name)?;
            match n {
                Some(1) if min == max => Ok(vec![*min]),
                Some(n) if *n > MAX_CANDIDATES => Err(too_many(source, &format!("{key}.n"), n)),
                Some(n) if *n >= 2 => Ok((0..*n)
                    .map(|k| min + (max - min) * k as f64 / (*n - 1) as f64)
                    .collect()),
                _ => Err(InputError::new(
                    source,
                    format!("{key}.n"),
                    n.map_or("(missing)".to_string(), |n| n.to_string()),
                    "a grid range needs n >= 2 values (ends included)",
                )),
            }
        }
    }
}

/// `--shard i/N`: the `index`-th of `count` deterministic shares (counted from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// `"i/N"` with `0 <= i < N`.
    pub fn parse(text: &str) -> Result<Self, InputError> {
        let bad = |reason: &str| InputError::flag("--shard", text, reason.to_string());
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected i/N, for instance 0/4"))?;
        let (index, count) = match (i.trim().parse::<usize>(), n.trim().parse::<usize>()) {
            (Ok(i), Ok(n)) => (i, n),
            _ => return Err(bad("expected i/N with whole numbers, for instance 0/4")),
        };
        if count == 0 || index >= count {
            return Err(bad("needs N >= 1 and 0 <= i < N"));
        }
        Ok(Self { index, count })
    }

    /// Whether candidate `k` (its index in the whole sweep) is this shard's.
    pub fn takes(&self, k: usize) -> bool {
        k % self.count == self.index
    }
}
