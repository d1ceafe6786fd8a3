//! The sweep's candidate regions: grid counts and values by hand, the Latin hypercube's one
//! sample per stratum and reproducibility, shards that partition the sweep, and errors that
//! name the key.

use downwash::sweep::candidates::{RegionSpace, Shard};

fn space(text: &str) -> RegionSpace {
    toml::from_str(text).unwrap()
}

#[test]
fn a_grid_is_every_combination_that_is_a_region() {
    // y1 in {0, 0.25, 0.5}, y2 in {0.5, 1}: (0.5, 0.5) is not a region; 5 of 6 pairs are, each
    // with 2 chord fractions and one spacing.
    let s = space(
        "y1 = { min = 0.0, max = 0.5, n = 3 }\ny2 = [0.5, 1.0]\nc_mov = [0.2, 0.3]\ndy_cp = 3.0",
    );
    let c = s.candidates("spec.toml").unwrap();
    assert_eq!(c.regions.len(), 10);
    assert_eq!(c.left_out, 2);
    let y1: Vec<f64> = c.regions.iter().map(|r| r.y1).collect();
    assert_eq!(y1[..4], [0.0, 0.0, 0.0, 0.0]);
    assert!(c.regions.iter().all(|r| r.y2 > r.y1 && r.dy_cp == 3.0));
    assert!(
        c.regions
            .iter()
            .any(|r| r.y1 == 0.25 && r.y2 == 0.5 && r.c_mov == 0.3)
    );
}

#[test]
fn a_latin_hypercube_puts_one_sample_in_every_stratum_of_every_axis() {
    let text = "sampling = \"latin_hypercube\"\ncount = 50\nseed = 7\n\
                y1 = { min = 0.0, max = 0.4 }\ny2 = { min = 0.6, max = 1.0 }\n\
                c_mov = { min = 0.1, max = 0.35 }\ndy_cp = { min = 1.5, max = 4.5 }";
    let c = space(text).candidates("spec.toml").unwrap();
    assert_eq!(c.regions.len(), 50, "every sample is a region here");
    type Value = fn(&downwash::movables::Region) -> f64;
    let axes: [(Value, f64, f64); 4] = [
        (|r| r.y1, 0.0, 0.4),
        (|r| r.y2, 0.6, 1.0),
        (|r| r.c_mov, 0.1, 0.35),
        (|r| r.dy_cp, 1.5, 4.5),
    ];
    for (value, min, max) in axes {
        let mut strata: Vec<usize> = c
            .regions
            .iter()
            .map(|r| ((value(r) - min) / (max - min) * 50.0).floor() as usize)
            .collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..50).collect::<Vec<_>>());
    }
    assert_eq!(
        space(text).candidates("spec.toml").unwrap(),
        c,
        "same seed, same sample"
    );
    let other = space(&text.replace("seed = 7", "seed = 8"))
        .candidates("spec.toml")
        .unwrap();
    assert_ne!(other, c, "another seed, another sample");
}

#[test]
fn shards_partition_the_candidates() {
    let n = 103;
    for count in [1, 2, 3, 7] {
        let mut taken = vec![0; n];
        for index in 0..count {
            let shard = Shard::parse(&format!("{index}/{count}")).unwrap();
            for (k, t) in taken.iter_mut().enumerate() {
                if shard.takes(k) {
                    *t += 1;
                }
            }
        }
        assert!(taken.iter().all(|&t| t == 1), "{count} shards");
    }
    for bad in ["3/3", "1", "a/2", "0/0"] {
        let error = Shard::parse(bad).unwrap_err().to_string();
        assert!(error.contains("--shard") && error.contains(bad), "{error}");
    }
}

#[test]
fn bad_region_spaces_name_the_key() {
    let cases = [
        (
            "y1 = { min = 0.0, max = 0.5 }\ny2 = 1.0\nc_mov = 0.2\ndy_cp = 3.0",
            "regions.y1.n",
        ),
        ("y1 = []\ny2 = 1.0\nc_mov = 0.2\ndy_cp = 3.0", "regions.y1"),
        (
            "y1 = { min = 0.5, max = 0.1, n = 2 }\ny2 = 1.0\nc_mov = 0.2\ndy_cp = 3.0",
            "regions.y1",
        ),
        (
            "sampling = \"latin_hypercube\"\ny1 = 0.0\ny2 = 1.0\nc_mov = 0.2\ndy_cp = 3.0",
            "regions.count",
        ),
        (
            "sampling = \"latin_hypercube\"\ncount = 4\ny1 = [0.0, 0.1]\ny2 = 1.0\nc_mov = 0.2\ndy_cp = 3.0",
            "regions.y1",
        ),
        (
            "sampling = \"sobol\"\ny1 = 0.0\ny2 = 1.0\nc_mov = 0.2\ndy_cp = 3.0",
            "regions.sampling",
        ),
        (
            "count = 4\ny1 = 0.0\ny2 = 1.0\nc_mov = 0.2\ndy_cp = 3.0",
            "regions.count",
        ),
        ("y1 = 0.6\ny2 = 0.5\nc_mov = 0.2\ndy_cp = 3.0", "regions"),
    ];
    for (text, key) in cases {
        let error = space(text).candidates("spec.toml").unwrap_err().to_string();
        assert!(
            error.contains("spec.toml") && error.contains(key),
            "{text}: {error}"
        );
    }
    let unknown: Result<RegionSpace, _> =
        toml::from_str("y1 = 0.0\ny2 = 1.0\nc_mov = 0.2\ndy_cp = 3.0\ny3 = 1.0");
    assert!(unknown.is_err(), "unknown keys are errors");
}
