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
    # OpenMDAO's forward differences of fresh solves, against the component's differences
    # along the optimum (central, step 1e-6): two different stencils and paths.
    data = p.check_partials(method="fd", form="forward", step=1e-6, out_stream=None)["layout"]
    # Relative to each output's gradient norm: a derivative near zero (the roll's hinge moment
    # along the span) is read against the output's own scale of change.
    for output in OUTPUTS:
        fd = np.array([data[(output, name)]["J_fd"].item() for name in ("y1", "y2", "c_mov")])
        analytic = np.array(
            [data[(output, name)]["J_fwd"].item() for name in ("y1", "y2", "c_mov")]
        )
        norm = np.linalg.norm(fd)
        assert norm > 0.0, output
        error = np.max(np.abs(analytic - fd)) / norm
        assert error <= 1e-4, f"d{output}: {analytic} against {fd} ({error:.1e} of the norm)"


def test_outputs_are_the_probe_of_the_sweep(in_root):
    p = problem((0.0, 1.0))
    p.set_val("y1", 0.1234)
    p.set_val("y2", 0.8123)
    p.set_val("c_mov", 0.237)
    p.run_model()
    # The RBM-only weighting: the objective is the RBM ratio itself.
    assert abs(p.get_val("objective")[0] - p.get_val("rbm_ratio")[0]) < 1e-12
    assert 0.5 < p.get_val("rbm_ratio")[0] < 1.0
    hinge_all, hinge_roll = p.get_val("hinge_all_nm")[0], p.get_val("hinge_roll_nm")[0]
    assert hinge_all > hinge_roll > 0.0


def test_a_flight_point_the_aircraft_lacks_is_an_input_error(in_root):
    layout = MovableLayout(spec="sweeps/layout.toml", flight_point=99)
    p = om.Problem()
    p.model.add_subsystem("layout", layout)
    with pytest.raises(downwash.InputError, match="flight_point = 99"):
        p.setup()
