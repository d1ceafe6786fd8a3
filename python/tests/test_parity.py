"""The package against the CLI: the same numbers (to 1e-12), the same files, the same errors."""

import csv
import json
import math
import subprocess

import numpy as np
import pytest

import downwash

TOLERANCE = 1e-12


def close(a, b):
    return a == b or abs(a - b) <= TOLERANCE * max(1.0, abs(a), abs(b))


def assert_same(python, cli, where="result"):
    """`python` (converted) equals `cli` (plain JSON) everywhere, numbers to 1e-12."""
    if isinstance(cli, dict):
        if isinstance(python, dict) and set(python) == set(cli):
            for key in cli:
                assert_same(python[key], cli[key], f"{where}.{key}")
            return
        raise AssertionError(f"{where}: keys {sorted(python)} against {sorted(cli)}")
    if isinstance(cli, list) and cli and all(isinstance(item, dict) for item in cli):
        # A list of records became a dict of columns.
        for k, record in enumerate(cli):
            for key, value in record.items():
                assert_same(_item(python[key], k), value, f"{where}[{k}].{key}")
        return
    if isinstance(cli, list):
        assert len(python) == len(cli), f"{where}: {len(python)} against {len(cli)} items"
        for k, value in enumerate(cli):
            assert_same(_item(python, k), value, f"{where}[{k}]")
        return
    if isinstance(cli, float) or isinstance(python, float):
        assert close(float(python), float(cli)), f"{where}: {python} against {cli}"
        return
    assert python == cli, f"{where}: {python!r} against {cli!r}"


def _item(container, k):
    item = container[k]
    return item.item() if isinstance(item, np.generic) else item


def read_cli_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def test_paper_study_rows_equal_the_cli_results_csv(in_root, cli_binary, tmp_path):
    subprocess.run(
        [cli_binary, "optimise", "sweeps/paper.toml", "--out", tmp_path / "cli"],
        check=True,
        capture_output=True,
    )
    expected = read_cli_csv(tmp_path / "cli" / "results.csv")
    rows = downwash.optimise("sweeps/paper.toml")
    assert set(rows) == set(expected[0]), "the columns of results.csv"
    assert all(len(column) == len(expected) for column in rows.values())
    checked = 0
    for k, row in enumerate(expected):
        for name, text in row.items():
            value = rows[name][k]
            if name == "net":  # a path inside the run's own folder
                assert (text == "") == (value == "" or value is None)
                continue
            if text == "":
                assert isinstance(value, str) and value == "" or math.isnan(value), (name, k)
                continue
            try:
                number = float(text)
            except ValueError:
                assert value == text, (name, k, value, text)
                continue
            assert close(float(value), number), f"{name}[{k}]: {value} against {text}"
            checked += 1
    assert checked > 200, "the study's numbers were compared"
    # The README's "done when": the paper's Table 6 flight points reduce the RBM.
    mla = rows["problem"] == "MLA"
    assert np.nanmax(rows["rbm_reduction_pct"][mla]) > 5.0


def test_trim_with_a_movable_equals_trim_json(in_root, cli_binary, tmp_path):
    region = downwash.Region(0.5, 0.9, 0.3, 4.0)
    aircraft = downwash.Aircraft.from_toml("sweeps/aircraft/uharw.toml")
    basis = region.basis(aircraft)
    net = np.linspace(-0.02, 0.03, basis.n_ctrl_u * basis.n_ctrl_v).reshape(
        (basis.n_ctrl_u, basis.n_ctrl_v), order="F"
    )
    python = aircraft.trim(8, "M1b", region=region, control_points=net)
    net_csv = tmp_path / "net.csv"
    lines = ["i,l,value"] + [
        f"{i},{l},{float(net[i, l])!r}"
        for l in range(basis.n_ctrl_v)
        for i in range(basis.n_ctrl_u)
    ]
    net_csv.write_text("\n".join(lines) + "\n")
    argv = [cli_binary, "trim", "sweeps/aircraft/uharw.toml", "--flight-point", "8"]
    argv += ["--manoeuvre", "M1b", "--region", str(region), "--control-points", net_csv, "--json"]
    cli = json.loads(subprocess.run(argv, check=True, capture_output=True, text=True).stdout)
    # The net file's path differs (a temporary one), nothing else.
    python["movable"].pop("spec")
    cli["movable"].pop("spec")
    assert_same(python, cli, "trim")
    assert isinstance(python["section_loads"], dict), "stations as numpy columns"


def test_aero_and_mesh_equal_the_cli(in_root, cli_binary):
    aircraft = downwash.Aircraft("sweeps/aircraft/uharw.toml")
    argv = [cli_binary, "aero", aircraft.path, "--mach", "0.78", "--alpha-deg", "2.0", "--json"]
    cli = json.loads(subprocess.run(argv, check=True, capture_output=True, text=True).stdout)
    python = aircraft.aero(0.78, 2.0)
    assert_same(python, cli, "aero")
    # PanelAero's VLM on the same lattice (the library's doctest): 7.642731626 per rad.
    assert abs(python["CL_alpha"] - 7.642731626) < 1e-8
    mesh = aircraft.mesh()
    assert mesh["panels"]["corners"].shape == (920, 4, 3)
    assert mesh["panels"]["normal"].shape == (920, 3)


def test_the_basis_times_a_net_is_the_field_the_cli_draws(in_root):
    # Two paths: the basis matrix (`field --basis`) times a net in numpy, against the CLI's
    # own movable (`field --json`) built from the net's CSV.
    aircraft = downwash.Aircraft("sweeps/aircraft/uharw.toml")
    region = downwash.Region(0.2, 0.75, 0.25, 3.0)
    basis = region.basis(aircraft)
    rng = np.random.default_rng(7)
    net = rng.uniform(-0.05, 0.05, (basis.n_ctrl_u, basis.n_ctrl_v))
    field = region.field(net)
    w = basis.downwash(net)
    panels = field["panels"]
    assert np.max(np.abs(w[panels["index"]] - panels["w"])) <= 1e-15
    covered = np.zeros(basis.matrix.shape[0], dtype=bool)
    covered[panels["index"]] = True
    assert np.all(w[~covered] == 0.0)
    # Partition of unity: the basis functions of a fully covered panel sum to one.
    inside = basis.data["rows"]["coverage"] == 1.0
    sums = basis.matrix[basis.panels[inside]].sum(axis=1)
    assert inside.sum() > 50 and np.max(np.abs(sums - 1.0)) < 1e-12


def test_bad_input_raises_input_error_naming_the_key(in_root):
    spec = {
        "aircraft": "sweeps/aircraft/uharw.toml",
        "flight_points": [8],
        "surface": "flaperon",
        "region": {"y1": 0.0, "y2": 1.0, "c_mov": 0.2, "dy_cp": 3.0},
        "hq": {"roll_rate_deg_s": -15.0},
    }
    with pytest.raises(downwash.InputError, match=r"hq\.roll_rate_deg_s.*-15"):
        downwash.optimise(spec)
    with pytest.raises(downwash.InputError, match="--flight-point = 99"):
        downwash.Aircraft("sweeps/aircraft/uharw.toml").trim(99, "M1b")
    with pytest.raises(downwash.InputError, match="nope.toml"):
        downwash.Aircraft.from_toml("nope.toml")
    assert issubclass(downwash.InputError, ValueError)
