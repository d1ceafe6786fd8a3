"""Optimise a movable layout with OpenMDAO's SLSQP, as the paper's chain did, and compare the
answer with `downwash sweep` on the same ranges.

Run from the repository's root, with the package and OpenMDAO installed
(`pip install ./python[openmdao]`):

    python python/examples/openmdao_layout.py

The sweep (python/examples/layout_fp8.toml) screens a grid of regions at flight point 8,
solves the best exactly and refines the best of them with its own SQP. SLSQP then starts
from the sweep's best exact region, with the same ranges and the same band of spans (in which
the region keeps its number of spanwise control points), and minimises the same objective
through `downwash.openmdao.MovableLayout`. Both should end at the same layout.
"""

import os
import sys
import tempfile

import numpy as np
import openmdao.api as om

import downwash
from downwash.openmdao import MovableLayout

SPEC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "layout_fp8.toml")
FLIGHT_POINT, DY_CP, WEIGHTS = 8, 3.0, (0.25, 0.85)
RANGES = {"y1": (0.0, 0.5), "y2": (0.5, 1.0), "c_mov": (0.15, 0.35)}


def semi_span(aircraft, surface="wing"):
    panels = aircraft.mesh()["panels"]
    return float(np.max(panels["corners"][panels["surface"] == surface][:, :, 1]))


def span_band(span_fraction, span_m):
    """The spans y2 - y1 with the same number of spanwise control points (as the sweep's
    refinement): round(span / spacing) fixed, kept a micrometre per metre off the band's
    edges, where the count (and the program's shape) changes."""
    spacing, margin = DY_CP / span_m, 1e-6
    count = round(span_fraction / spacing)
    if count <= 2:
        return 1e-3, 2.5 * spacing - margin
    return (count - 0.5) * spacing + margin, (count + 0.5) * spacing - margin


def main():
    with tempfile.TemporaryDirectory(prefix="downwash-example-") as folder:
        downwash.sweep(SPEC, os.path.join(folder, "sweep"), backend="cpu", progress=False)
        rows = downwash._convert.read_csv(os.path.join(folder, "sweep", "results.csv"))
    exact = np.flatnonzero((rows["stage"] == "exact") & rows["feasible"])
    start = exact[np.argmin(rows["objective"][exact])]
    refined = int(np.flatnonzero(rows["stage"] == "refined")[0])

    aircraft = downwash.Aircraft("sweeps/aircraft/uharw.toml")
    band = span_band(rows["y2"][start] - rows["y1"][start], semi_span(aircraft))

    # OpenMDAO's own output folder (`openmdao_layout_out`) under out/, beside downwash's.
    os.environ.setdefault("OPENMDAO_WORKDIR", os.path.abspath("out"))
    problem = om.Problem(name="openmdao_layout", reports=False)
    model = problem.model
    layout = MovableLayout(spec=SPEC, flight_point=FLIGHT_POINT, dy_cp=DY_CP, weights=WEIGHTS)
    model.add_subsystem("layout", layout, promotes=["*"])
    model.add_subsystem("span", om.ExecComp("span = y2 - y1"), promotes=["*"])
    for name, (lower, upper) in RANGES.items():
        model.set_input_defaults(name, float(rows[name][start]))
        model.add_design_var(name, lower=lower, upper=upper)
    model.add_constraint("span", lower=band[0], upper=band[1])
    model.add_objective("objective")
    problem.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", tol=1e-9, maxiter=60, disp=False)
    problem.setup()
    failed = problem.run_driver().success is False

    found = {name: float(problem.get_val(name)[0]) for name in (*RANGES, "objective", "rbm_ratio")}
    print(
        f"start (the sweep's best exact region): y1={rows['y1'][start]:.4f} "
        f"y2={rows['y2'][start]:.4f} c_mov={rows['c_mov'][start]:.4f} "
        f"objective {rows['objective'][start]:.6f}"
    )
    print(
        f"SLSQP (OpenMDAO):      y1={found['y1']:.4f} y2={found['y2']:.4f} "
        f"c_mov={found['c_mov']:.4f} objective {found['objective']:.6f}, "
        f"RBM reduced {100 * (1 - found['rbm_ratio']):.2f} %"
    )
    print(
        f"downwash sweep (SQP):  y1={rows['y1'][refined]:.4f} y2={rows['y2'][refined]:.4f} "
        f"c_mov={rows['c_mov'][refined]:.4f} objective {rows['objective'][refined]:.6f}, "
        f"RBM reduced {rows['rbm_reduction_pct'][refined]:.2f} %"
    )
    gap = found["objective"] - rows["objective"][refined]
    print(
        f"objective: SLSQP minus sweep = {gap:.2e} "
        f"({gap / rows['objective'][refined]:.1e} relative)"
    )
    if failed:
        print("SLSQP did not report convergence", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
