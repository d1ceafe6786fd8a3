"""Peer check and timing: PanelAero's doublet-lattice method on a lattice written by
`downwash mesh --full`, for a complex downwash, beside `downwash aero --reduced-frequency`.

Not part of the build or the tests (the project does not depend on Python). Use it to produce
reference numbers and side-by-side timings:

    pip install panelaero==2025.8 numpy
    downwash mesh MODEL.toml --full --out /tmp/mesh.json
    python3 benches/peers/panelaero_dlm.py /tmp/mesh.json --mach 0.5 --k 0.3 --cref 1.0 \
        [--downwash W.csv] [--method quartic] [--out dcp.json]

`--k` is Nastran's reduced frequency, omega c_ref / (2 U); PanelAero's own `k` is omega / U, so
the script passes 2 k / c_ref. Without `--downwash` the downwash is a unit plunge-like
`w = N_z` (real). Prints `{"panels", "calc_Qjj_s", "CL": {re, im}, ...}` and, with `--out`,
writes `{"dcp": [{re, im}, ...]}` in mesh order.
"""

import argparse
import csv
import json
import os
import sys
import time

import numpy as np
from panelaero import DLM

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from panelaero_vlm import aerogrid  # noqa: E402  (the same lattice conversion as the VLM check)


def dlm_grid(mesh):
    grid = aerogrid(mesh)
    corners = np.array(
        [p["corners"] if p["side"] == "right" else [p["corners"][i] for i in (3, 2, 1, 0)] for p in mesh["panels"]]
    )
    c1, c2, c3, c4 = (corners[:, i, :] for i in range(4))
    l1, l2, b1 = c2 - c1, c3 - c4, c4 - c1
    lm = 0.5 * (l1 + l2)
    # The doublet line's midpoint (the sending point of the DLM), 1/4 chord at mid-span.
    grid["offset_l"] = c1 + 0.25 * lm + 0.5 * b1
    return grid


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("mesh")
    parser.add_argument("--mach", type=float, default=0.0)
    parser.add_argument("--k", type=float, required=True)
    parser.add_argument("--cref", type=float, required=True)
    parser.add_argument("--area", type=float, default=1.0)
    parser.add_argument("--downwash", default=None)
    parser.add_argument("--method", default="quartic")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    with open(args.mesh) as f:
        mesh = json.load(f)
    if mesh.get("model") != "full":
        raise SystemExit("write the mesh with `downwash mesh --full`")
    grid = dlm_grid(mesh)
    if args.downwash:
        with open(args.downwash) as f:
            rows = list(csv.DictReader(f))
        w = np.array([float(r["re"]) + 1j * float(r["im"]) for r in rows])
    else:
        w = grid["N"][:, 2].astype(complex)
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        qjj = DLM.calc_Qjj(grid, args.mach, 2.0 * args.k / args.cref, method=args.method)
        times.append(time.perf_counter() - start)
    dcp = qjj @ w
    cl = np.sum(dcp * grid["A"] * grid["N"][:, 2]) / args.area
    print(json.dumps({"panels": grid["n"], "calc_Qjj_s": sorted(times)[len(times) // 2],
                      "CL": {"re": float(cl.real), "im": float(cl.imag)}}))
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"dcp": [{"re": float(c.real), "im": float(c.imag)} for c in dcp]}, f)


if __name__ == "__main__":
    main()
