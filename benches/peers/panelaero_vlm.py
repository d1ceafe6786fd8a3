"""Peer check and timing: PanelAero's VLM on a lattice written by `downwash mesh --full`.

Not part of the build or the tests (the project does not depend on Python). Use it to produce
reference numbers and side-by-side timings:

    pip install panelaero==2025.8 numpy
    downwash mesh sweeps/aircraft/uharw.toml --full --out /tmp/mesh.json
    python3 benches/peers/panelaero_vlm.py /tmp/mesh.json --mach 0.78 --area 153.76

Prints CL_alpha (sum of dcp A N_z / S for w = N_z) and the wall time of PanelAero's
`calc_Qjj` (assembly and inversion of the influence matrix).

`--cutoff 1e-12` replaces PanelAero's absolute cut-off (`epsilon = 10e-6` in its VLM.py: a
segment is dropped where |r1|, |r2| or |r1 x r2| is below it) before running. On lattices with
sub-millimetre panels, such as the elliptic wing's tip in tests/vlm_reference.rs, the stock
cut-off drops real influence; downwash's cut-off is relative to each horseshoe's size.
"""

import argparse
import importlib.util
import inspect
import json
import time

import numpy as np
from panelaero import VLM


def vlm_with_cutoff(cutoff):
    """PanelAero's VLM module with its absolute cut-off replaced."""
    source = inspect.getsource(VLM)
    if "epsilon = 10e-6" not in source:
        raise SystemExit("this PanelAero version has no `epsilon = 10e-6` to replace")
    spec = importlib.util.spec_from_loader("panelaero_vlm_cutoff", loader=None)
    module = importlib.util.module_from_spec(spec)
    exec(source.replace("epsilon = 10e-6", f"epsilon = {cutoff!r}"), module.__dict__)
    return module


def aerogrid(mesh):
    # PanelAero orders corners by increasing y (its bound vortex runs from corner 1's side to
    # corner 4's); downwash writes port panels inboard first, so swap their spanwise edges.
    corners = np.array(
        [p["corners"] if p["side"] == "right" else [p["corners"][i] for i in (3, 2, 1, 0)] for p in mesh["panels"]]
    )
    c1, c2, c3, c4 = (corners[:, i, :] for i in range(4))
    l1, l2, b1, b2 = c2 - c1, c3 - c4, c4 - c1, c3 - c2
    lm, bm = 0.5 * (l1 + l2), 0.5 * (b1 + b2)
    normal = np.array([p["normal"] for p in mesh["panels"]])
    j = c1 + 0.75 * lm + 0.5 * b1
    return {
        "n": len(corners),
        "l": lm[:, 0],
        "A": np.linalg.norm(np.cross(lm, bm), axis=1),
        "N": normal,
        "offset_j": j,
        "offset_k": j,
        "offset_l": j,
        "offset_P1": c1 + 0.25 * l1,
        "offset_P3": c4 + 0.25 * l2,
    }


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("mesh")
    parser.add_argument("--mach", type=float, default=0.0)
    parser.add_argument("--area", type=float, required=True)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cutoff", type=float, default=None)
    args = parser.parse_args()
    vlm = VLM if args.cutoff is None else vlm_with_cutoff(args.cutoff)
    with open(args.mesh) as f:
        mesh = json.load(f)
    if mesh.get("model") != "full":
        raise SystemExit("write the mesh with `downwash mesh --full`")
    grid = aerogrid(mesh)
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        qjj, _ = vlm.calc_Qjj(grid, args.mach)
        times.append(time.perf_counter() - start)
    w = grid["N"][:, 2]
    dcp = qjj @ w
    cl_alpha = float(np.sum(dcp * grid["A"] * grid["N"][:, 2]) / args.area)
    print(json.dumps({"panels": grid["n"], "CL_alpha": cl_alpha, "calc_Qjj_s": sorted(times)[len(times) // 2]}))


if __name__ == "__main__":
    main()
