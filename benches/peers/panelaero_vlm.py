"""Peer check and timing: PanelAero's VLM on a lattice written by `downwash mesh --full`.

Not part of the build or the tests (the project does not depend on Python). Use it to produce
reference numbers and side-by-side timings:

    pip install panelaero==2025.8 numpy
    downwash mesh sweeps/aircraft/uharw.toml --full --out /tmp/mesh.json
    python3 benches/peers/panelaero_vlm.py /tmp/mesh.json --mach 0.78 --area 153.76

Prints CL_alpha (sum of dcp A N_z / S for w = N_z) and the wall time of PanelAero's
`calc_Qjj` (assembly and inversion of the influence matrix).
"""

import argparse
import json
import time

import numpy as np
from panelaero import VLM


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
    args = parser.parse_args()
    with open(args.mesh) as f:
        mesh = json.load(f)
    if mesh.get("model") != "full":
        raise SystemExit("write the mesh with `downwash mesh --full`")
    grid = aerogrid(mesh)
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        qjj, _ = VLM.calc_Qjj(grid, args.mach)
        times.append(time.perf_counter() - start)
    w = grid["N"][:, 2]
    dcp = qjj @ w
    cl_alpha = float(np.sum(dcp * grid["A"] * grid["N"][:, 2]) / args.area)
    print(json.dumps({"panels": grid["n"], "CL_alpha": cl_alpha, "calc_Qjj_s": sorted(times)[len(times) // 2]}))


if __name__ == "__main__":
    main()
