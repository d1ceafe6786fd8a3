"""`MovableLayout`: its outputs are the sweep's numbers for the same layout, and its partials
agree with OpenMDAO's finite differences of fresh solves."""

import numpy as np
import pytest

om = pytest.importorskip("openmdao.api")

import downwash  # noqa: E402
from downwash.openmdao import MovableLayout  # noqa: E402

OUTPUTS = ("objective", "rbm_ratio", "hinge_all_nm", "hinge_roll_nm")


def problem(weights):
    p = om.Problem()
    layout = MovableLayout(spec="sweeps/layout.toml", flight_point=8, dy_cp=3.0, weights=weights)
    p.model.add_subsystem("layout", layout, promotes=["*"])
    p.setup()
    return p


@pytest.mark.parametrize("weights", [(0.0, 1.0), (0.25, 0.85)])
def test_check_partials_agrees_with_finite_differences(in_root, weights):
    p = problem(weights)
    # Away from the switches of the HQ tie-break's vertex (see tests/sweep_refine.rs).
    p.set_val("y1", 0.1234)
    p.set_val("y2", 0.8123)
    p.set_val("c_mov", 0.237)
    p.run_model()
    # OpenMDAO's central differences of fresh HQ and MLA solves at y +- 1e-6, against the
    # component's derivatives along the optima (solved once, moved with their active sets).
    data = p.check_partials(method="fd", form="central", step=1e-6, out_stream=None)["layout"]
    for output in OUTPUTS:
        fd = np.array([data[(output, name)]["J_fd"].item() for name in ("y1", "y2", "c_mov")])
        analytic = np.array(
            [data[(output, name)]["J_fwd"].item() for name in ("y1", "y2", "c_mov")]
        )
        norm = np.linalg.norm(fd)
        assert norm > 0.0, output
        # Each derivative to 1e-4 of itself, or of the output's gradient norm where it is
        # far smaller than the others (the roll's hinge moment along the span).
        scale = np.maximum(np.abs(fd), 1e-2 * norm)
        error = np.max(np.abs(analytic - fd) / scale)
        assert error <= 1e-4, f"d{output}: {analytic} against {fd} ({error:.1e})"


def test_outputs_are_the_sweeps_rows(in_root, tmp_path):
    # `downwash sweep`'s exact stage solves these layouts on its own path (interior-point
    # solutions, where the component takes the optima's vertices: 1e-6 apart at most).
    spec = "python/examples/layout_fp8.toml"
    downwash.sweep(spec, tmp_path / "sweep", backend="cpu", progress=False)
    rows = downwash._convert.read_csv(tmp_path / "sweep" / "results.csv")
    weights = (rows["w_hinge"][0], rows["w_rbm"][0])
    p = om.Problem(reports=False)
    layout = MovableLayout(spec=spec, flight_point=8, dy_cp=3.0, weights=weights)
    p.model.add_subsystem("layout", layout, promotes=["*"])
    p.setup()
    checked = 0
    for k in np.flatnonzero(rows["stage"] != "screen"):
        for name in ("y1", "y2", "c_mov"):
            p.set_val(name, rows[name][k])
        p.run_model()
        expected = {
            "objective": rows["objective"][k],
            "rbm_ratio": 1.0 - rows["rbm_reduction_pct"][k] / 100.0,
            "hinge_all_nm": rows["hinge_all_nm"][k],
            "hinge_roll_nm": rows["hinge_roll_nm"][k],
        }
        for name, value in expected.items():
            got = p.get_val(name)[0]
            assert abs(got - value) <= 1e-5 * abs(value), f"row {k} {name}: {got} vs {value}"
        checked += 1
    assert checked == 6, "the five exact rows and the refined one"


def test_a_flight_point_the_aircraft_lacks_is_an_input_error(in_root):
    layout = MovableLayout(spec="sweeps/layout.toml", flight_point=99)
    p = om.Problem()
    p.model.add_subsystem("layout", layout)
    with pytest.raises(downwash.InputError, match="flight_point = 99"):
        p.setup()
