//! A sharded campaign where clusters are ordinary: tasks killed at any moment and resumed,
//! requeued on another CPU model, a second run on a busy folder, shards of different screens,
//! and a merge that is itself killed. The reference is one uninterrupted single run of the
//! same spec: what the campaign ends with must be its files, byte for byte.

mod common;

use common::{Scratch, Sequence};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// 16 regions (of 18 on the grid) x 2 weightings at flight points 6 and 8, the best 3 solved
/// exactly, the best of each weighting refined, one rigid flap and the best layouts' maps:
/// every stage and every output, in a few seconds.
fn campaign_spec(scratch: &Scratch) -> String {
    scratch.file(
        "campaign.toml",
        &format!(
            "aircraft = \"{ROOT}/sweeps/aircraft/uharw.toml\"\nflight_points = [6, 8]\n\
             chordwise = \"rigid\"\nbackend = \"cpu\"\n[regions]\nsampling = \"grid\"\n\
             y1 = {{ min = 0.0, max = 0.4, n = 3 }}\ny2 = {{ min = 0.6, max = 1.0, n = 3 }}\n\
             c_mov = [0.15, 0.25]\ndy_cp = [3.0]\n[hq]\nroll_rate_deg_s = 15.0\n\
             [limits]\nalpha_deg = 10.0\nelevator_deg = 15.0\n[mla]\nload_factor = 2.5\n\
             weights = [[0.65, 0.45], [0.15, 0.95]]\n[screening]\ntop_k = 3\n\
             [refinement]\nmax_iter = 8\n[outputs]\ndiscretise_k_max = 1\n"
        ),
    )
}

fn command(args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_downwash"));
    command
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    command
}

fn finishes(mut command: Command) {
    let output = command.output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// Where a run writing `folder` has got to, from its store (read-only: the test never
/// writes it): no store yet, screening, exact solves, refining, or its outputs (the store
/// says complete). Ordered as a run reaches them.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
enum Reached {
    Nothing,
    Screening,
    Exact,
    Refining,
    Outputs,
}

fn reached(folder: &Path) -> Reached {
    use rusqlite::{Connection, OpenFlags};
    let path = folder.join("results.sqlite");
    if !path.exists() {
        return Reached::Nothing;
    }
    let Ok(connection) = Connection::open_with_flags(&path, OpenFlags::SQLITE_OPEN_READ_ONLY)
    else {
        return Reached::Nothing;
    };
    let scalar = |sql: &str| -> Option<String> {
        connection
            .query_row(sql, [], |r| r.get::<_, String>(0))
            .ok()
    };
    let count = |stage: &str| {
        connection
            .query_row(
                "SELECT COUNT(*) FROM batches WHERE stage = ?1",
                [stage],
                |r| r.get::<_, i64>(0),
            )
            .unwrap_or(0)
    };
    if scalar("SELECT value FROM meta WHERE key = 'complete'").as_deref() == Some("true") {
        Reached::Outputs
    } else if count("refined") > 0 {
        Reached::Refining
    } else if count("exact") > 0 {
        Reached::Exact
    } else {
        Reached::Screening
    }
}

/// Runs `args` (writing `folder`) and SIGKILLs it a moment after it reaches `target`, again
/// (up to three runs) where it ended first; returns whether a kill struck.
fn kill_at(args: &[&str], folder: &Path, target: Reached, draws: &mut Sequence) -> bool {
    (0..3).any(|_| kill_once(args, folder, target, draws))
}

/// Runs `args` (writing `folder`) and SIGKILLs it a moment (7.5-15 ms, drawn) after it is
/// seen at `target` or past it (a stage of a few milliseconds can fall between two looks, and
/// a run left to finish would leave nothing for the kills after it); returns whether it was
/// killed (it may end first).
fn kill_once(args: &[&str], folder: &Path, target: Reached, draws: &mut Sequence) -> bool {
    let mut child: Child = command(args).spawn().unwrap();
    let delay = Duration::from_micros((7_500.0 * (1.0 + draws.next())) as u64);
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        let seen = reached(folder);
        if seen >= target {
            std::thread::sleep(delay);
            let running = child.try_wait().unwrap().is_none();
            let _ = child.kill();
            let _ = child.wait();
            eprintln!(
                "{target:?} (seen {seen:?}) in {}: killed {running}",
                folder.display()
            );
            return running;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("{args:?} did not reach {target:?}");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn read(folder: &Path, file: &str) -> Vec<u8> {
    std::fs::read(folder.join(file)).unwrap_or_else(|e| panic!("{}: {e}", folder.display()))
}

/// `summary.json` without its `run` object (the timings and what this run screened).
fn summary(folder: &Path) -> serde_json::Value {
    let mut value: serde_json::Value =
        serde_json::from_slice(&read(folder, "summary.json")).unwrap();
    value.as_object_mut().unwrap().remove("run");
    value
}

/// Four shards, each killed twice (SIGKILL, at instants drawn from a seeded generator, while
/// screening, while solving exactly, or while writing its outputs) and resumed each time with
/// a plain `--resume`; then a merge killed while it assembles the shards' journals, twice
/// while it refines and twice while it writes its outputs, and resumed each time with
/// `--resume`. The merged
/// `results.csv`, `pareto.csv` and `summary.json` (its `run` object aside) equal one
/// uninterrupted single run's byte for byte, and at least 12 of the kills struck a running
/// process.
#[test]
fn a_campaign_killed_at_every_stage_ends_with_the_single_runs_files() {
    let scratch = Scratch::new("campaign-chaos");
    let spec = campaign_spec(&scratch);
    let folder = |name: &str| scratch.0.join(name);
    let whole = folder("whole");
    finishes(command(&["sweep", &spec, "--out", whole.to_str().unwrap()]));
    let mut draws = Sequence::new(0x00c0_ffee_0032);
    // Each shard's two kills in the order a run reaches them (a resume starts where the
    // last run stopped).
    let stages = [
        [Reached::Screening, Reached::Exact],
        [Reached::Exact, Reached::Outputs],
        [Reached::Screening, Reached::Outputs],
        [Reached::Exact, Reached::Outputs],
    ];
    let mut killed = 0;
    let mut shards: Vec<PathBuf> = Vec::new();
    for (i, targets) in stages.iter().enumerate() {
        let out = folder(&format!("shard{i}"));
        let shard = format!("{i}/4");
        let args = [
            "sweep",
            &spec,
            "--out",
            out.to_str().unwrap(),
            "--shard",
            &shard,
            "--resume",
        ];
        for &target in targets {
            killed += usize::from(kill_at(&args, &out, target, &mut draws));
        }
        finishes(command(&args));
        shards.push(out);
    }
    let merged = folder("merged");
    let mut args: Vec<&str> = vec!["merge"];
    args.extend(shards.iter().map(|s| s.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap(), "--resume"]);
    for target in [
        Reached::Screening,
        Reached::Refining,
        Reached::Refining,
        Reached::Outputs,
        Reached::Outputs,
    ] {
        killed += usize::from(kill_at(&args, &merged, target, &mut draws));
    }
    let mut merge = command(&args);
    merge.stderr(Stdio::piped());
    finishes(merge);
    for file in ["results.csv", "pareto.csv"] {
        assert!(
            read(&whole, file) == read(&merged, file),
            "{file}: the merged campaign differs from the single run"
        );
    }
    assert_eq!(summary(&whole), summary(&merged));
    assert!(killed >= 12, "only {killed} kills struck a running process");
}

/// A shard started on one CPU model and requeued on another resumes: the store's identity is
/// its inputs and its screen, not the processor's name (which `DOWNWASH_TEST_CPU_NAME` stands
/// in for here); its files equal an uninterrupted shard's.
#[test]
fn a_shard_requeued_on_another_cpu_model_resumes() {
    let scratch = Scratch::new("campaign-cpu");
    let spec = campaign_spec(&scratch);
    let out = scratch.0.join("requeued");
    let whole = scratch.0.join("whole");
    let shard = ["--shard", "1/2", "--quiet"];
    let run = |folder: &Path, cpu: &str, resume: bool| {
        let mut args = vec!["sweep", &spec, "--out", folder.to_str().unwrap()];
        args.extend(shard);
        if resume {
            args.push("--resume");
        }
        let mut command = command(&args);
        command.env("DOWNWASH_TEST_CPU_NAME", cpu);
        command
    };
    finishes(run(&whole, "Vendor A 1234", false));
    // Killed while screening or solving on the first machine, requeued on the second.
    let mut child = run(&out, "Vendor A 1234", false).spawn().unwrap();
    while reached(&out) != Reached::Exact && child.try_wait().unwrap().is_none() {
        std::thread::sleep(Duration::from_millis(1));
    }
    let _ = child.kill();
    let _ = child.wait();
    finishes(run(&out, "Vendor B 5678", true));
    for file in ["results.csv", "pareto.csv"] {
        assert!(read(&whole, file) == read(&out, file), "{file}");
    }
}

/// A second run on a folder another run is writing is refused with one line that names the
/// process holding it; the first run finishes untouched.
#[test]
fn a_second_run_on_a_busy_folder_is_refused_naming_the_first() {
    let scratch = Scratch::new("campaign-lock");
    let spec = campaign_spec(&scratch);
    let out = scratch.0.join("busy");
    let out_text = out.to_str().unwrap();
    let mut first = command(&["sweep", &spec, "--out", out_text])
        .spawn()
        .unwrap();
    while reached(&out) == Reached::Nothing && first.try_wait().unwrap().is_none() {
        std::thread::sleep(Duration::from_millis(1));
    }
    let second = command(&["sweep", &spec, "--out", out_text, "--resume"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("in use by another downwash run")
            && stderr.contains(&format!("process {}", first.id()))
            && stderr.trim().lines().count() == 1,
        "{stderr}"
    );
    assert!(first.wait().unwrap().success());
}

/// Shards screened by different screens (the CPU's simplex and its PDHG twin, as a cluster's
/// GPU and CPU nodes would with `backend = "auto"`) are refused by name; with
/// `--mixed-screens` they merge, and the summary lists both screens.
#[test]
fn shards_of_different_screens_merge_only_when_asked() {
    let scratch = Scratch::new("campaign-mixed");
    let spec = campaign_spec(&scratch);
    let shard = |i: usize, screen: &str| {
        let out = scratch.0.join(format!("s{i}"));
        let index = format!("{i}/2");
        let mut command = command(&[
            "sweep",
            &spec,
            "--out",
            out.to_str().unwrap(),
            "--shard",
            &index,
        ]);
        command.env("DOWNWASH_CPU_SCREEN", screen);
        finishes(command);
        out
    };
    let (s0, s1) = (shard(0, "simplex"), shard(1, "pdhg"));
    let merged = scratch.0.join("merged");
    let args = [
        "merge",
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ];
    common::assert_input_error(
        &args,
        &[
            "different screens",
            "cpu, simplex",
            "cpu, pdhg",
            "--mixed-screens",
        ],
    );
    let mut mixed = args.to_vec();
    mixed.push("--mixed-screens");
    finishes(command(&mixed));
    let screens = summary(&merged)["screens"].clone();
    let screens: Vec<&str> = screens
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert!(
        screens.len() == 2 && screens[0].starts_with("cpu, pdhg, ") && screens[1] == "cpu, simplex",
        "{screens:?}"
    );
}

/// A merge streams: 8 shard stores holding 10^7 screened rows in all (10^6 regions x 10
/// weightings at one flight point, written directly by this test as shards would write them,
/// since screening that many on 2 cores takes too long), merged by `downwash merge` with a peak
/// resident memory under 1 GiB (read from `/proc` while it runs). A measurement: minutes and
/// about 6 GB of disk, so it runs only when asked (`cargo test --release --test campaign --
/// --ignored`); the guide's Slurm page (`docs/slurm.md`) reports it.
#[test]
#[ignore = "a measurement of minutes and gigabytes; run with --ignored"]
fn a_merge_of_ten_million_rows_stays_under_a_gigabyte() {
    use downwash::movables::Region;
    use downwash::sweep::execute::{BATCH, EXACT_BATCH, Row, Stage};
    use downwash::sweep::store::{Journal, Store};
    let scratch = Scratch::new("campaign-ten-million");
    let weights: Vec<String> = (0..10)
        .map(|k| {
            format!(
                "[{:.2}, {:.2}]",
                1.05 - 0.1 * k as f64,
                0.05 + 0.1 * k as f64
            )
        })
        .collect();
    let aircraft = format!("{ROOT}/sweeps/aircraft/uharw.toml");
    let text = format!(
        "aircraft = \"{aircraft}\"\nflight_points = [8]\nchordwise = \"rigid\"\nbackend = \"cpu\"\n\
         [regions]\nsampling = \"grid\"\ny1 = {{ min = 0.0, max = 0.49, n = 100 }}\n\
         y2 = {{ min = 0.5, max = 1.0, n = 100 }}\nc_mov = {{ min = 0.15, max = 0.35, n = 100 }}\n\
         dy_cp = [3.0]\n[mla]\nload_factor = 2.5\nweights = [{}]\n[screening]\ntop_k = 3\n\
         [refinement]\nsqp = false\n[outputs]\ndiscretise_k_max = 0\nmaps = false\n",
        weights.join(", ")
    );
    let spec_path = scratch.file("ten_million.toml", &text);
    let sweep = downwash::sweep::spec::load(Path::new(&spec_path)).unwrap();
    let regions = &sweep.candidates.regions;
    let n_w = sweep.spec.mla.weights.len();
    assert_eq!(regions.len() * n_w, 10_000_000);
    let row = |k: usize, region: Region, w: usize, stage: Stage| {
        // A score that orders the regions of each weighting differently.
        let score = ((k * 2_654_435_761 + w * 40_503) % 1_000_003) as f64 / 1_000_003.0;
        Row {
            region_index: k,
            region,
            weights: sweep.spec.mla.weights[w],
            flight_point: 8,
            q_pa: 12_800.0,
            objective: Some(score),
            rbm_reduction_pct: Some(10.0 * score),
            hinge_roll_nm: Some(1e4),
            hinge_mla_nm: Some(2e4 * score),
            hinge_all_nm: Some(1e4 + 2e4 * score),
            feasible: true,
            status: "optimal".into(),
            stage,
            net: (stage == Stage::Exact).then(|| vec![0.1; 4 * 11]),
            n_ctrl_u: 4,
            weighting: w,
            gust: None,
            refine_stop: None,
        }
    };
    let clock = Instant::now();
    let count = 8;
    let mut shards = Vec::new();
    for s in 0..count {
        let folder = scratch.0.join(format!("shard{s}"));
        std::fs::create_dir_all(&folder).unwrap();
        let mut store = Store::create(&folder, "ten million").unwrap();
        let mine: Vec<(usize, Region)> = regions
            .iter()
            .copied()
            .enumerate()
            .filter(|(k, _)| k % count == s)
            .collect();
        for (b, chunk) in mine.chunks(BATCH).enumerate() {
            let rows: Vec<Row> = chunk
                .iter()
                .flat_map(|&(k, r)| (0..n_w).map(move |w| (k, r, w)))
                .map(|(k, r, w)| row(k, r, w, Stage::Screen))
                .collect();
            store.record(8, Stage::Screen, b, &rows).unwrap();
        }
        // The shard's own top 3 of every weighting, solved "exactly".
        let mut chosen = std::collections::BTreeSet::new();
        for w in 0..n_w {
            let mut ranked: Vec<&(usize, Region)> = mine.iter().collect();
            ranked.sort_by(|a, b| {
                let key = |&&(k, r): &&(usize, Region)| row(k, r, w, Stage::Screen).objective;
                key(a).partial_cmp(&key(b)).unwrap().then(a.0.cmp(&b.0))
            });
            chosen.extend(ranked.iter().take(3).map(|&&(k, _)| (k, w)));
        }
        let picked: Vec<usize> = {
            let mut p: Vec<usize> = chosen.iter().map(|&(k, _)| k).collect();
            p.dedup();
            p
        };
        for (b, chunk) in picked.chunks(EXACT_BATCH).enumerate() {
            let rows: Vec<Row> = chosen
                .iter()
                .filter(|(k, _)| chunk.contains(k))
                .map(|&(k, w)| row(k, regions[k], w, Stage::Exact))
                .collect();
            store.record(8, Stage::Exact, b, &rows).unwrap();
        }
        let inputs = "ten million rows".to_string();
        for (key, value) in [
            ("inputs", inputs),
            ("backend", "cpu, simplex".into()),
            ("shard", format!("{s}/{count}")),
            ("complete", "true".into()),
            ("spec", spec_path.clone()),
            ("spec_text", text.clone()),
            ("aircraft", aircraft.clone()),
            ("aircraft_text", std::fs::read_to_string(&aircraft).unwrap()),
        ] {
            store.set_meta(key, &value).unwrap();
        }
        shards.push(folder);
    }
    eprintln!(
        "8 shard stores written in {:.0} s",
        clock.elapsed().as_secs_f64()
    );
    let merged = scratch.0.join("merged");
    let mut args = vec!["merge".to_string()];
    args.extend(shards.iter().map(|s| s.display().to_string()));
    args.extend(["--out".into(), merged.display().to_string()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let clock = Instant::now();
    let mut child = command(&args).spawn().unwrap();
    let status = format!("/proc/{}/status", child.id());
    let mut peak_kb = 0_u64;
    while child.try_wait().unwrap().is_none() {
        if let Some(kb) = std::fs::read_to_string(&status).ok().and_then(|text| {
            let line = text.lines().find(|l| l.starts_with("VmHWM:"))?.to_string();
            line.split_whitespace().nth(1)?.parse().ok()
        }) {
            peak_kb = peak_kb.max(kb);
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(child.wait().unwrap().success());
    let lines = std::io::BufRead::lines(std::io::BufReader::new(
        std::fs::File::open(merged.join("results.csv")).unwrap(),
    ))
    .count();
    eprintln!(
        "merged 10^7 rows in {:.0} s, peak resident memory {:.0} MiB, results.csv {lines} lines",
        clock.elapsed().as_secs_f64(),
        peak_kb as f64 / 1024.0
    );
    assert_eq!(lines, 10_000_001);
    assert!(peak_kb < 1024 * 1024, "peak resident memory {peak_kb} kB");
}
