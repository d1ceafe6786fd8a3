"""`downwash.sweep`: the CLI's files and summary, its progress, and a Ctrl-C that a resume
finishes into what an uninterrupted run writes."""

import csv
import json
import subprocess

import pytest

import downwash
from downwash import _core

SPEC = {
    "aircraft": "sweeps/aircraft/uharw.toml",
    "flight_points": [8],
    "chordwise": "rigid",
    "backend": "cpu",
    "regions": {
        "sampling": "grid",
        "y1": {"min": 0.0, "max": 0.3, "n": 8},
        "y2": {"min": 0.6, "max": 1.0, "n": 8},
        "c_mov": [0.15, 0.2, 0.25, 0.3, 0.35],
        "dy_cp": [3.0],
    },
    "mla": {"load_factor": 2.5, "weights": [[0.55, 0.55], [0.05, 1.05]]},
    "screening": {"top_k": 5},
    # Two screening batches of 256 regions and a refinement: the run is far from its end
    # when the interrupt below is seen (within 50 ms of the first batch).
    "refinement": {"sqp": True, "max_iter": 4},
    "outputs": {"discretise_k_max": 0, "maps": False},
}


def rows(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory, cli_binary):
    folder = tmp_path_factory.mktemp("cli")
    spec = folder / "spec.toml"
    spec.write_text(_core.toml_from_json(json.dumps(_absolute(SPEC))))
    subprocess.run(
        [cli_binary, "sweep", spec, "--out", folder / "out", "--quiet"],
        check=True,
        capture_output=True,
    )
    return folder / "out"


def _absolute(spec):
    import os

    return {**spec, "aircraft": os.path.abspath(spec["aircraft"])}


def test_sweep_writes_what_the_cli_writes_and_reports_progress(in_root, cli_run, tmp_path):
    events = []
    summary = downwash.sweep(SPEC, tmp_path / "out", backend="cpu", progress=False)
    assert summary["regions"] == 320 and summary["exact"] > 0
    assert rows(tmp_path / "out" / "results.csv") == rows(cli_run / "results.csv")
    # The progress callback sees every stage from start to finish.
    _core.run(
        [
            "sweep",
            str(cli_run.parent / "spec.toml"),
            "--out",
            str(tmp_path / "again"),
            "--backend",
            "cpu",
        ],
        lambda event, stage, count: events.append((event, stage, count)),
    )
    starts = [(stage, count) for event, stage, count in events if event == "start"]
    assert starts[0] == ("screen fp 8", 320) and starts[1][0] == "exact fp 8"
    for stage, total in starts:
        done = 0
        for event, s, count in events:
            if event == "start":
                current = s
            elif event == "advance" and current == stage:
                done += count
        assert done == total, (stage, done, total)


def test_an_interrupted_sweep_resumes_to_the_uninterrupted_results(in_root, cli_run, tmp_path):
    out = tmp_path / "out"

    def interrupt(event, stage, count):
        # What a Ctrl-C does: the waiting call raises, and the sweep stops at its next batch.
        if event == "advance":
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _core.run(["sweep", str(cli_run.parent / "spec.toml"), "--out", str(out)], interrupt)
    assert not (out / "results.csv").exists(), "stopped before the end"
    summary = downwash.sweep(cli_run.parent / "spec.toml", out, progress=False, resume=True)
    # The first batch was in the store before its progress reached the callback; how far the
    # run got past it before it saw the stop depends on the machine.
    # (Rows: a region for each of the two weightings.)
    batch_rows = 2 * 256
    assert summary["screened"] == 2 * 320
    assert summary["run"]["screened_now"] <= summary["screened"] - batch_rows, "the first batch was kept"
    assert rows(out / "results.csv") == rows(cli_run / "results.csv")


def test_a_bad_sweep_spec_names_its_key(in_root, tmp_path):
    spec = {**SPEC, "screening": {"top_k": 0}}
    with pytest.raises(downwash.InputError, match="top_k"):
        downwash.sweep(spec, tmp_path / "out", progress=False)


def test_the_spec_backend_is_the_default(in_root, tmp_path):
    # Without `backend=`, the spec's `backend` key decides: "gpu" runs on a GPU adapter (Mesa's
    # lavapipe in CI) or is refused where there is none; never the CPU that `auto` would pick
    # on a machine without a hardware GPU.
    regions = {**SPEC["regions"], "y1": [0.0, 0.2], "y2": [0.8, 1.0], "c_mov": [0.2]}
    spec = {**SPEC, "backend": "gpu", "regions": regions, "refinement": {"sqp": False}}
    try:
        summary = downwash.sweep(spec, tmp_path / "out", progress=False)
    except downwash.InputError as error:
        assert "--backend" in str(error) and "gpu" in str(error)
    else:
        assert summary["run"]["backend"].startswith(("gpu", "cpu (fallback from gpu")), summary
