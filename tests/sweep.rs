//! The sweeper: the screen's recall of the exact ranking (every region also solved exactly),
//! exact rows reproduced by `downwash trim` in a separate process, runs that are byte-identical
//! on one thread and on two, and spec errors that name the key.

mod common;

use common::{Scratch, downwash, json, read_csv};
use downwash::backend::cpu::CpuBackend;
use downwash::sweep::candidates::Shard;
use downwash::sweep::execute::{self, Stage};
use downwash::sweep::spec;
use downwash::sweep::store::MemoryJournal;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn spec_text(regions: &str, points: &str, weights: &str, top_k: usize) -> String {
    format!(
        "aircraft = \"{ROOT}/sweeps/aircraft/uharw.toml\"\nflight_points = {points}\n\
         [regions]\n{regions}\n[mla]\nload_factor = 2.5\nweights = {weights}\n\
         [screening]\ntop_k = {top_k}\n"
    )
}

const ELEVEN: &str = "[[1.05, 0.05], [0.95, 0.15], [0.85, 0.25], [0.75, 0.35], [0.65, 0.45], \
                      [0.55, 0.55], [0.45, 0.65], [0.35, 0.75], [0.25, 0.85], [0.15, 0.95], [0.05, 1.05]]";

/// 300 regions at 12.8 kPa, every one solved exactly (a `top_k` as large as the grid passes
/// the regions the screen found infeasible on to the exact stage too, so a region the screen
/// wrongly rejects would show): for every weighting, the exact top 10 lie within the screen's
/// top 100 (recall >= 0.95 over all weightings).
#[test]
fn the_screen_recalls_the_exact_top_ten() {
    let scratch = Scratch::new("sweep-recall");
    let regions = "y1 = { min = 0.0, max = 0.4, n = 5 }\ny2 = { min = 0.6, max = 1.0, n = 5 }\n\
                   c_mov = [0.15, 0.2, 0.25, 0.3]\ndy_cp = [2.0, 3.0, 4.0]";
    let path = scratch.file("recall.toml", &spec_text(regions, "[8]", ELEVEN, 300));
    let mut everything = spec::load(std::path::Path::new(&path)).unwrap();
    assert_eq!(everything.candidates.regions.len(), 300);
    everything.spec.refinement.sqp = false;
    let exhaustive = execute::run(
        &everything,
        &CpuBackend::default(),
        Shard::WHOLE,
        &mut MemoryJournal::default(),
    )
    .unwrap();
    let mut screened = everything.clone();
    screened.spec.screening.top_k = Some(100);
    let top_hundred = execute::run(
        &screened,
        &CpuBackend::default(),
        Shard::WHOLE,
        &mut MemoryJournal::default(),
    )
    .unwrap();
    let weights = &everything.spec.mla.weights;
    let solved = exhaustive
        .rows
        .iter()
        .filter(|r| r.stage == Stage::Exact)
        .count();
    assert_eq!(solved, 300 * weights.len(), "every region solved exactly");
    let (mut found, mut wanted) = (0, 0);
    for w in weights {
        let mut exact: Vec<(f64, usize)> = exhaustive
            .rows
            .iter()
            .filter(|r| r.weights == *w && r.feasible && r.stage == Stage::Exact)
            .map(|r| (r.objective.unwrap(), r.region_index))
            .collect();
        exact.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The screen's top 100 are the rows it passed on to the exact stage.
        let passed: Vec<usize> = top_hundred
            .rows
            .iter()
            .filter(|r| r.weights == *w && r.stage == Stage::Exact)
            .map(|r| r.region_index)
            .collect();
        assert!(passed.len() <= 100);
        for (_, region) in exact.iter().take(10) {
            wanted += 1;
            if passed.contains(region) {
                found += 1;
            }
        }
    }
    let recall = found as f64 / wanted as f64;
    eprintln!("recall of the exact top 10 in the screen's top 100: {found} of {wanted}");
    assert!(recall >= 0.95, "recall {recall}");
}

/// Shards pool other problems than the whole run does (the HQ screens go 16 problems to a
/// register, and a shard's batches hold other regions), yet every row the shards store equals
/// the whole run's to the bit, on 300 regions, and the journal the merge assembles from the
/// shards' journals is the whole run's, batch for batch.
#[test]
fn shards_screen_every_region_as_the_whole_run_does() {
    let scratch = Scratch::new("sweep-shards-300");
    let regions = "y1 = { min = 0.0, max = 0.4, n = 5 }\ny2 = { min = 0.6, max = 1.0, n = 5 }\n\
                   c_mov = [0.15, 0.2, 0.25, 0.3]\ndy_cp = [2.0, 3.0, 4.0]";
    let path = scratch.file(
        "shards.toml",
        &spec_text(regions, "[8]", "[[1.0, 1.0], [0.2, 1.0]]", 4),
    );
    let mut sweep = spec::load(std::path::Path::new(&path)).unwrap();
    assert_eq!(sweep.candidates.regions.len(), 300);
    sweep.spec.refinement.sqp = false;
    let run = |shard: Shard| {
        let mut journal = MemoryJournal::default();
        execute::run(&sweep, &CpuBackend::default(), shard, &mut journal).unwrap();
        journal
    };
    let whole = run(Shard::WHOLE);
    let shards = [
        run(Shard::parse("0/2").unwrap()),
        run(Shard::parse("1/2").unwrap()),
    ];
    let key = |r: &execute::Row| (r.stage, r.region_index, r.weighting);
    let sorted = |mut rows: Vec<execute::Row>| {
        rows.sort_by_key(key);
        rows
    };
    // The shards solve exactly their own top 4, the whole run only the overall top 4.
    let screens = |rows: Vec<execute::Row>| -> Vec<execute::Row> {
        sorted(
            rows.into_iter()
                .filter(|r| r.stage == Stage::Screen)
                .collect(),
        )
    };
    let stored = screens(shards.iter().flat_map(|j| j.rows()).collect());
    assert_eq!(stored.len(), 300 * 2);
    assert!(
        stored == screens(whole.rows()),
        "a shard's screened row differs from the whole run's"
    );
    let mut merged = MemoryJournal::default();
    let journals: Vec<&dyn downwash::sweep::store::Journal> = shards
        .iter()
        .map(|j| j as &dyn downwash::sweep::store::Journal)
        .collect();
    downwash::sweep::merge::merge_into(&journals, &sweep, &mut merged).unwrap();
    assert!(
        merged.batches() == whole.batches(),
        "the merged journal differs from the whole run's"
    );
}

/// At a pure-hinge weighting every region's hinge moment is divided by one scale (the paper
/// region's `M_beta,max` at the flight point), so the best exact row is the one with the least
/// hinge moment in N m, whatever its size; with `hinge_scale_nm` the scale is the one given.
#[test]
fn a_pure_hinge_weighting_ranks_every_region_on_one_scale() {
    let scratch = Scratch::new("sweep-hinge-scale");
    let regions = "y1 = [0.0, 0.2, 0.4]
y2 = [0.6, 0.8, 1.0]
c_mov = [0.15, 0.3]
dy_cp = [2.0, 4.0]";
    let text = spec_text(regions, "[8]", "[[1.0, 0.0]]", 36);
    for scale in [None, Some(2.0e5)] {
        let text = match scale {
            Some(v) => format!("hinge_scale_nm = {v}\n{text}"),
            None => text.clone(),
        };
        let path = scratch.file("hinge.toml", &text);
        let mut sweep = spec::load(std::path::Path::new(&path)).unwrap();
        sweep.spec.refinement.sqp = false;
        let result = execute::run(
            &sweep,
            &CpuBackend::default(),
            Shard::WHOLE,
            &mut MemoryJournal::default(),
        )
        .unwrap();
        let exact: Vec<_> = result
            .rows
            .iter()
            .filter(|r| r.feasible && r.stage == Stage::Exact)
            .collect();
        assert!(exact.len() >= 10, "{} feasible exact rows", exact.len());
        let scales: Vec<f64> = exact
            .iter()
            .map(|r| r.hinge_all_nm.unwrap() / r.objective.unwrap())
            .collect();
        for s in &scales {
            assert!((s / scales[0] - 1.0).abs() < 1e-9, "one scale: {scales:?}");
        }
        if let Some(v) = scale {
            assert!(
                (scales[0] / v - 1.0).abs() < 1e-12,
                "{} against {v}",
                scales[0]
            );
        }
        let best = exact
            .iter()
            .min_by(|a, b| a.objective.unwrap().total_cmp(&b.objective.unwrap()))
            .unwrap();
        let least = exact
            .iter()
            .map(|r| r.hinge_all_nm.unwrap())
            .fold(f64::INFINITY, f64::min);
        assert_eq!(
            best.hinge_all_nm.unwrap(),
            least,
            "the best is the least hinge moment"
        );
        eprintln!(
            "scale {:.0} N m: best {:?} with {least:.0} N m",
            scales[0], best.region
        );
    }
}

/// `downwash sweep SPEC --out OUT --backend cpu`, to add to and run.
fn sweep_command(spec: &str, out: &std::path::Path) -> std::process::Command {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_downwash"));
    command.args([
        "sweep",
        spec,
        "--out",
        out.to_str().unwrap(),
        "--backend",
        "cpu",
    ]);
    command
}

/// Runs `command`, failing the test with its stderr unless it succeeds.
fn succeeds(command: &mut std::process::Command) {
    let run = command.output().unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

fn small_spec(scratch: &Scratch) -> String {
    let regions = "y1 = [0.0, 0.3]\ny2 = [0.7, 1.0]\nc_mov = [0.2, 0.3]\ndy_cp = 3.0";
    scratch.file(
        "small.toml",
        &spec_text(regions, "[6, 8]", "[[1.05, 0.05], [0.05, 1.05]]", 2),
    )
}

/// The documented columns, the exact and refined rows' hinge moments reproduced by
/// `downwash trim` on their own nets (1e-6), refined rows never worse than the exact row they
/// started from, and a summary with its counts.
#[test]
fn exact_sweep_rows_are_reproduced_by_trim() {
    let scratch = Scratch::new("sweep-trim");
    let spec = small_spec(&scratch);
    let out = scratch.0.join("out");
    let run = sweep_command(&spec, &out).output().unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        !stderr.contains("ETA"),
        "no progress bars when stderr is not a terminal: {stderr}"
    );
    let rows = read_csv(&out.join("results.csv"));
    let refined: Vec<_> = rows.iter().filter(|r| r["stage"] == "refined").collect();
    assert_eq!(
        rows.len() - refined.len(),
        8 * 2 * 2,
        "regions x weightings x flight points"
    );
    assert_eq!(refined.len(), 2 * 2, "one per weighting and flight point");
    // No refined layout is worse than the best exact row of its weighting, which it started
    // from; at least one is better.
    let mut better = 0;
    for r in &refined {
        let best = rows
            .iter()
            .filter(|e| e["stage"] == "exact" && e["status"] == "optimal")
            .filter(|e| e["flight_point"] == r["flight_point"] && e["w_hinge"] == r["w_hinge"])
            .map(|e| e["objective"].parse::<f64>().unwrap())
            .fold(f64::INFINITY, f64::min);
        let value: f64 = r["objective"].parse().unwrap();
        assert!(value <= best, "refined {value} against exact {best}");
        if value < best * (1.0 - 1e-6) {
            better += 1;
        }
    }
    assert!(better >= 1, "no refinement improved a layout");
    let columns = "y1,y2,c_mov,dy_cp,w_hinge,w_rbm,flight_point,q_pa,objective,rbm_reduction_pct,\
                   hinge_roll_nm,hinge_mla_nm,hinge_all_nm,feasible,status,stage,refine_stop,region,surface,manoeuvre,net,\
                   gust_rbm_clean_nm,gust_rbm_preview_nm,gust_reduction_preview_pct,gust_rbm_law_nm,\
                   gust_reduction_law_pct,gust_rbm_causal_nm,gust_reduction_causal_pct,gust_causal_status,\
                   gust_hinge_nm,gust_status,gust_objective,combined_objective";
    let header = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(header.lines().next().unwrap(), columns);
    let model = format!("{ROOT}/sweeps/aircraft/uharw.toml");
    let mut checked = 0;
    for row in rows
        .iter()
        .filter(|r| r["stage"] != "screen" && r["status"].starts_with("optimal"))
    {
        let net = out.join(&row["net"]);
        let result = json(&[
            "trim",
            &model,
            "--flight-point",
            &row["flight_point"],
            "--manoeuvre",
            &row["manoeuvre"],
            "--region",
            &row["region"],
            "--control-points",
            net.to_str().unwrap(),
            "--surface",
            &row["surface"],
            "--json",
        ]);
        let trim = result["hinge_moment_total"].as_f64().unwrap();
        let sweep: f64 = row["hinge_mla_nm"].parse().unwrap();
        assert!(
            (trim - sweep).abs() <= 1e-6 * sweep.abs().max(1.0),
            "{}: trim {trim} vs sweep {sweep}",
            row["region"]
        );
        checked += 1;
    }
    assert!(checked >= 8, "only {checked} exact and refined rows");
    discretised_front_is_the_front_on_the_full_trim(&out);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["screened"], 32);
    let mut figures = 0;
    for entry in std::fs::read_dir(out.join("figures")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        common::figures::assert_trustworthy_figure(&name, &std::fs::read_to_string(&path).unwrap());
        figures += 1;
    }
    assert!(
        out.join("figures/pareto_fronts.svg").exists() && figures >= 2,
        "the fronts and the best layouts' maps: {figures} figures"
    );
    // A best layout's map shows its roll (HQ) net above its pull-up (MLA) net, each with its
    // colour scale (the figure check above), and its region outlined in black on both.
    for entry in std::fs::read_dir(out.join("figures")).unwrap() {
        let path = entry.unwrap().path();
        if !path.to_string_lossy().contains("best_fp") {
            continue;
        }
        let svg = std::fs::read_to_string(&path).unwrap();
        let texts = common::figures::texts(&svg);
        for heading in ["HQ net: the 15 deg/s roll", "MLA net: the 2.5 g pull-up"] {
            assert!(
                texts.iter().any(|t| t.starts_with(heading)),
                "{}: no {heading:?} in {texts:?}",
                path.display()
            );
        }
        let outlined = svg
            .split("<polygon")
            .filter(|p| p.contains("stroke=\"black\""))
            .count();
        assert_eq!(
            outlined,
            2,
            "{}: the region outlined {outlined} times",
            path.display()
        );
    }
    assert_eq!(summary["run"]["backend"], "cpu");
    assert!(summary["run"]["candidates_per_s"].as_f64().unwrap() > 0.0);
    // 8 regions x 2 flight points: an HQ screen each, and an MLA screen (both weightings at
    // once) for each that rolls; all on the CPU, at the level `DOWNWASH_SIMD` asks or the best.
    let by = &summary["run"]["screened_by"];
    assert_eq!(by["gpu"], 0, "{by}");
    let cpu = by["cpu"].as_u64().unwrap();
    assert!((16..=32).contains(&cpu), "{by}");
    let simd = summary["run"]["simd"].as_str().unwrap();
    assert_eq!(
        simd,
        downwash::backend::cpu::SimdLevel::from_env()
            .unwrap()
            .name()
    );
}

/// The front as rigid flaps: K = 0, the continuous net re-trimmed by the full flexible trim,
/// gives the front row's RBM reduction and hinge moment (computed on the affine model).
fn discretised_front_is_the_front_on_the_full_trim(out: &std::path::Path) {
    let front = read_csv(&out.join("pareto.csv"));
    let discretised = read_csv(&out.join("discretised.csv"));
    let continuous: Vec<_> = discretised.iter().filter(|r| r["k"] == "0").collect();
    assert_eq!(continuous.len(), front.len());
    assert_eq!(
        discretised.len(),
        4 * front.len(),
        "K = 0..=3 per front row"
    );
    for (d, f) in continuous.iter().zip(&front) {
        for (a, b) in [("rbm_reduction_pct", 1e-6), ("hinge_mla_nm", 1e-6)] {
            let (x, y): (f64, f64) = (d[a].parse().unwrap(), f[a].parse().unwrap());
            assert!(
                (x - y).abs() <= b * y.abs().max(1.0),
                "{a}: discretised K = 0 {x} against the front's {y}"
            );
        }
    }
}

/// The same spec on one thread and on two: byte-identical results.csv and pareto.csv.
#[test]
fn a_sweep_is_the_same_on_one_thread_and_on_two() {
    let scratch = Scratch::new("sweep-threads");
    let spec = small_spec(&scratch);
    let mut files = Vec::new();
    for threads in ["1", "2"] {
        let out = scratch.0.join(format!("out{threads}"));
        succeeds(sweep_command(&spec, &out).env("RAYON_NUM_THREADS", threads));
        files.push(["results.csv", "pareto.csv"].map(|f| std::fs::read(out.join(f)).unwrap()));
    }
    assert!(
        files[0] == files[1],
        "the files differ between 1 and 2 threads"
    );
}

#[test]
fn bad_sweep_specs_name_the_key() {
    let scratch = Scratch::new("sweep-errors");
    let regions = "y1 = 0.0\ny2 = 1.0\nc_mov = 0.2\ndy_cp = 3.0";
    let base = spec_text(regions, "[8]", "[[1.0, 1.0]]", 2);
    let cases = [
        (base.replace("top_k = 2", "top_k = 0"), "screening.top_k"),
        (
            base.replace("top_k = 2", "top_k = 2\ntop_fraction = 0.1"),
            "screening.top_fraction",
        ),
        (
            base.replace(
                "flight_points = [8]",
                "flight_points = [8]\nbackend = \"tpu\"",
            ),
            "backend",
        ),
        (
            base.replace("flight_points = [8]", "flight_points = [8]\nrefine = true"),
            "refine",
        ),
        (
            base.replace("flight_points = [8]", "flight_points = [12]"),
            "flight_points",
        ),
        (
            format!("{base}[refinement]\nmax_iter = 0\n"),
            "refinement.max_iter",
        ),
        (
            format!("{base}[refinement]\nsqp = true\nmethod = \"newton\"\n"),
            "method",
        ),
        (
            format!("{base}[outputs]\ndiscretise_k_max = 40\n"),
            "outputs.discretise_k_max",
        ),
        (
            base.replace("[[1.0, 1.0]]", "[[1.0, 1.0], [0.5, 1.0], [1.0, 1.0]]"),
            "mla.weights[2] = [1, 1]: repeats weighting [0]",
        ),
        (
            format!("hinge_scale_nm = -3.0\n{base}"),
            "hinge_scale_nm = -3",
        ),
    ];
    for (k, (text, key)) in cases.iter().enumerate() {
        let path = scratch.file(&format!("bad{k}.toml"), text);
        common::assert_input_error(
            &[
                "sweep",
                &path,
                "--out",
                scratch.0.join("o").to_str().unwrap(),
            ],
            &[&path, key],
        );
    }
}

/// 5 x 5 x 2 x 2 regions (those that are regions) x 2 weightings at flight points 3 and 8, the
/// best 4 solved exactly.
fn hundred_region_spec(scratch: &Scratch, name: &str) -> String {
    let regions = "y1 = { min = 0.0, max = 0.4, n = 5 }\ny2 = { min = 0.6, max = 1.0, n = 5 }\n\
                   c_mov = [0.2, 0.3]\ndy_cp = [2.0, 3.0]";
    scratch.file(
        name,
        &spec_text(regions, "[3, 8]", "[[1.0, 1.0], [0.2, 1.0]]", 4),
    )
}

/// A sweep killed (SIGKILL) at several points and resumed each time ends with exactly the files
/// of an uninterrupted run: no row lost, none twice. A resume with another spec is refused.
#[test]
fn a_killed_sweep_resumes_to_the_uninterrupted_result() {
    let scratch = Scratch::new("sweep-kill");
    let spec = hundred_region_spec(&scratch, "kill.toml");
    let sweep = |out: &std::path::Path, resume: bool| {
        let mut command = sweep_command(&spec, out);
        if resume {
            command.arg("--resume");
        }
        command
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped());
        command
    };
    let whole = scratch.0.join("whole");
    assert!(sweep(&whole, false).status().unwrap().success());
    let killed = scratch.0.join("killed");
    // Kill points spread over a run (the first before the store even exists).
    let mut state = 0x2545_f491_u64;
    for k in 0..4 {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        let wait_ms = 100 + (state >> 33) % 1500;
        // As the Slurm script of docs/slurm.md: --resume once there is a store to resume.
        let has_store = killed.join("results.sqlite").exists();
        let mut child = sweep(&killed, k > 0 && has_store).spawn().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(wait_ms));
        let _ = child.kill();
        let _ = child.wait();
    }
    let finish = sweep(&killed, killed.join("results.sqlite").exists())
        .output()
        .unwrap();
    assert!(
        finish.status.success(),
        "{}",
        String::from_utf8_lossy(&finish.stderr)
    );
    for file in ["results.csv", "pareto.csv"] {
        assert!(
            std::fs::read(whole.join(file)).unwrap() == std::fs::read(killed.join(file)).unwrap(),
            "{file} differs after kills and resumes"
        );
    }
    let other = scratch.file(
        "other.toml",
        &std::fs::read_to_string(&spec)
            .unwrap()
            .replace("top_k = 4", "top_k = 3"),
    );
    let refused = std::process::Command::new(env!("CARGO_BIN_EXE_downwash"))
        .args([
            "sweep",
            &other,
            "--out",
            killed.to_str().unwrap(),
            "--resume",
        ])
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("another spec"));
}

/// `downwash export` writes the same files again from the store alone.
#[test]
fn export_rewrites_the_files_from_the_store() {
    let scratch = Scratch::new("sweep-export");
    let spec = small_spec(&scratch);
    let out = scratch.0.join("out");
    let run = sweep_command(&spec, &out).output().unwrap();
    assert!(run.status.success());
    let before = ["results.csv", "pareto.csv"].map(|f| std::fs::read(out.join(f)).unwrap());
    for f in ["results.csv", "pareto.csv"] {
        std::fs::remove_file(out.join(f)).unwrap();
    }
    let export = downwash(&["export", out.to_str().unwrap()]);
    assert!(
        export.status.success(),
        "{}",
        String::from_utf8_lossy(&export.stderr)
    );
    let after = ["results.csv", "pareto.csv"].map(|f| std::fs::read(out.join(f)).unwrap());
    assert!(before == after, "export differs from the run's own files");
}

/// Two shards merged give exactly the files of one unsharded run; a missing shard is refused.
#[test]
fn merged_shards_equal_one_run() {
    let scratch = Scratch::new("sweep-shards");
    let regions =
        "y1 = { min = 0.0, max = 0.4, n = 3 }\ny2 = [0.7, 1.0]\nc_mov = [0.2, 0.3]\ndy_cp = 3.0";
    let spec = scratch.file(
        "shards.toml",
        &spec_text(regions, "[8, 3]", "[[1.0, 1.0], [0.2, 1.0]]", 3),
    );
    let folder = |name: &str| scratch.0.join(name).display().to_string();
    let run = |extra: &[&str]| {
        let mut args = vec!["sweep", &spec, "--backend", "cpu"];
        args.extend_from_slice(extra);
        let output = downwash(&args);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
    };
    let (whole, shard0, shard1, merged) = (
        folder("whole"),
        folder("s0"),
        folder("s1"),
        folder("merged"),
    );
    run(&["--out", &whole]);
    run(&["--out", &shard0, "--shard", "0/2"]);
    run(&["--out", &shard1, "--shard", "1/2"]);
    let merge = downwash(&["merge", &shard0, &shard1, "--out", &merged]);
    assert!(
        merge.status.success(),
        "{}",
        String::from_utf8_lossy(&merge.stderr)
    );
    for file in ["results.csv", "pareto.csv"] {
        let read = |dir: &str| std::fs::read(std::path::Path::new(dir).join(file)).unwrap();
        assert!(
            read(&whole) == read(&merged),
            "{file}: merged shards differ from one run"
        );
    }
    // The merged store is the store of one run: resuming it there redoes nothing.
    run(&["--out", &merged, "--resume"]);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(std::path::Path::new(&merged).join("summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(summary["run"]["screened_now"], 0, "{summary}");
    for file in ["results.csv", "pareto.csv"] {
        let read = |dir: &str| std::fs::read(std::path::Path::new(dir).join(file)).unwrap();
        assert!(
            read(&whole) == read(&merged),
            "{file} after resuming the merged store"
        );
    }
    common::assert_input_error(
        &["merge", &shard0, "--out", &folder("half")],
        &["shard 1/2 is missing"],
    );
}

/// One spec at the scalar SIMD level and at the best one this CPU has, screened by the CPU's
/// PDHG twin (the simplex does not depend on the level): the screens differ in rounding only, so the same regions reach the exact stage, and the exact rows (clarabel on
/// the f64 model) agree to 1e-9. A resume at another level than the run began on is refused.
#[test]
fn a_sweep_at_two_simd_levels_solves_the_same_regions_exactly() {
    use downwash::backend::cpu::SimdLevel;
    let best = SimdLevel::best();
    if best == SimdLevel::Scalar {
        common::say(
            "skipped a_sweep_at_two_simd_levels_solves_the_same_regions_exactly: this CPU has only the scalar level",
        );
        return;
    }
    let scratch = Scratch::new("sweep-levels");
    let spec = hundred_region_spec(&scratch, "levels.toml");
    let run = |level: SimdLevel| {
        let out = scratch.0.join(level.name());
        succeeds(
            sweep_command(&spec, &out)
                .env("DOWNWASH_SIMD", level.name())
                .env("DOWNWASH_CPU_SCREEN", "pdhg"),
        );
        (out.clone(), read_csv(&out.join("results.csv")))
    };
    let (scalar_out, scalar) = run(SimdLevel::Scalar);
    let (_, vector) = run(best);
    let exact = |rows: &[std::collections::HashMap<String, String>]| {
        let key = [
            "y1",
            "y2",
            "c_mov",
            "dy_cp",
            "w_hinge",
            "w_rbm",
            "flight_point",
        ];
        rows.iter()
            .filter(|r| r["stage"] == "exact")
            .map(|r| (key.map(|k| r[k].clone()), r.clone()))
            .collect::<std::collections::BTreeMap<_, _>>()
    };
    let (scalar_exact, vector_exact) = (exact(&scalar), exact(&vector));
    assert!(scalar_exact.len() >= 8, "{} exact rows", scalar_exact.len());
    assert_eq!(
        scalar_exact.keys().collect::<Vec<_>>(),
        vector_exact.keys().collect::<Vec<_>>(),
        "the levels solved different regions exactly"
    );
    for (key, a) in &scalar_exact {
        let b = &vector_exact[key];
        for column in [
            "objective",
            "rbm_reduction_pct",
            "hinge_roll_nm",
            "hinge_mla_nm",
        ] {
            let (x, y) = (&a[column], &b[column]);
            match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(x), Ok(y)) => assert!(
                    (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                    "{key:?} {column}: scalar {x} against {best} {y}"
                ),
                _ => assert_eq!(x, y, "{key:?} {column}"),
            }
        }
    }
    let resumed = sweep_command(&spec, &scalar_out)
        .env("DOWNWASH_SIMD", best.name())
        .env("DOWNWASH_CPU_SCREEN", "pdhg")
        .arg("--resume")
        .output()
        .unwrap();
    assert_eq!(resumed.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        stderr.contains("scalar") && stderr.contains(best.name()) && stderr.contains("--resume"),
        "{stderr}"
    );
}

/// An output folder holding a user's file is refused by name (with or without `--resume`)
/// unless `--force`; `--resume` without a store starts one; `merge` and `export` blame the
/// folder they were given, not `--out`.
#[test]
fn folders_holding_what_downwash_did_not_write_are_refused() {
    let scratch = Scratch::new("sweep-folders");
    let spec = small_spec(&scratch);
    let mine = scratch.0.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("results.csv"), "my own results\n").unwrap();
    let mine_text = mine.to_str().unwrap();
    let foreign = mine.join("results.csv").display().to_string();
    for extra in [&[][..], &["--resume"][..]] {
        let mut args = vec!["sweep", &spec, "--out", mine_text, "--backend", "cpu"];
        args.extend_from_slice(extra);
        common::assert_input_error(&args, &["--out", &foreign, "did not write", "--force"]);
    }
    let paper = format!("{ROOT}/sweeps/paper.toml");
    common::assert_input_error(
        &["optimise", &paper, "--out", mine_text],
        &["--out", &foreign, "did not write"],
    );
    assert_eq!(
        std::fs::read_to_string(mine.join("results.csv")).unwrap(),
        "my own results\n"
    );
    let empty = scratch.0.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let empty_text = empty.to_str().unwrap();
    // `--resume` with nothing to resume starts the sweep (a job script always asks for it).
    let fresh = scratch.0.join("fresh");
    succeeds(sweep_command(&spec, &fresh).arg("--resume"));
    assert!(fresh.join("results.csv").exists());
    common::assert_input_error(
        &["export", empty_text],
        &["export = ", empty_text, "holds no results.sqlite"],
    );
    // A store of a version whose rows have no gust columns is refused by name, not with
    // SQLite's complaint about a column count.
    let old = scratch.0.join("old");
    std::fs::create_dir_all(&old).unwrap();
    let connection = rusqlite::Connection::open(old.join("results.sqlite")).unwrap();
    connection
        .execute_batch(
            "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
             CREATE TABLE rows (flight_point INTEGER NOT NULL, stage TEXT NOT NULL,
                 batch INTEGER NOT NULL, position INTEGER NOT NULL, net TEXT,
                 n_ctrl_u INTEGER NOT NULL);",
        )
        .unwrap();
    drop(connection);
    let old_text = old.to_str().unwrap();
    common::assert_input_error(
        &["export", old_text],
        &[
            "results.sqlite",
            "written by an older downwash",
            "another --out",
        ],
    );
    let merged = scratch.0.join("merged");
    common::assert_input_error(
        &[
            "merge",
            empty_text,
            mine_text,
            "--out",
            merged.to_str().unwrap(),
        ],
        &["merge = ", empty_text, "holds no results.sqlite"],
    );
    // A finished run's folder is downwash's own: a second run may resume into it.
    let out = scratch.0.join("out");
    succeeds(&mut sweep_command(&spec, &out));
    succeeds(sweep_command(&spec, &out).arg("--resume"));
    succeeds(sweep_command(&spec, &mine).arg("--force"));
}
