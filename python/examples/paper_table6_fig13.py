"""The paper's Table 6 and Fig. 13 from Python: the HQ and MLA study on the full and the
partial trailing edge, the RBM reductions against the paper's, and the MLA downwash and span
loads at flight point 8.

Run from the repository's root, with the package installed (`pip install ./python`; the
figures need matplotlib, `pip install ./python[plot]`):

    python python/examples/paper_table6_fig13.py [FOLDER]

It writes FOLDER/fig13a_mla_downwash_fp8.png and FOLDER/fig13b_mla_bending_fp8.png (FOLDER
defaults to out/python_fig13). The same numbers are in `downwash optimise sweeps/paper.toml
sweeps/partial_te.toml --out out/table6` (its table6.csv).
"""

import os
import sys
import tempfile

import numpy as np

import downwash

# Paper Table 6: RBM reduction [%] at three dynamic pressures, full and partial TE.
PAPER = {9400.0: (7.6, 8.5), 11700.0: (23.6, 23.4), 12800.0: (30.5, 29.1)}
FLIGHT_POINT = 8


def first_weighting_mla(rows):
    mla = rows["problem"] == "MLA"
    first = (
        mla
        & (rows["w_hinge"] == rows["w_hinge"][mla][0])
        & (rows["w_rbm"] == rows["w_rbm"][mla][0])
    )
    return np.flatnonzero(first)


def table6(full, partial):
    print("Table 6: RBM reduction in the 2.5 g pull-up [%]")
    print(f"{'q [kPa]':>8} {'full TE':>8} {'partial':>8} {'paper full':>11} {'paper partial':>14}")
    full_rows, partial_rows = first_weighting_mla(full), first_weighting_mla(partial)
    for k, p in zip(full_rows, partial_rows):
        q = full["q_pa"][k]
        paper = PAPER.get(q, (np.nan, np.nan))
        print(
            f"{q / 1e3:8.1f} {full['rbm_reduction_pct'][k]:8.1f} "
            f"{partial['rbm_reduction_pct'][p]:8.1f} {paper[0]:11.1f} {paper[1]:14.1f}"
        )


def fig13(rows, study_folder, figures):
    k = next(k for k in first_weighting_mla(rows) if rows["flight_point"][k] == FLIGHT_POINT)
    region = downwash.Region.parse(rows["region"][k])
    net = downwash.read_net(os.path.join(study_folder, rows["net"][k]))
    aircraft = downwash.Aircraft("sweeps/aircraft/uharw.toml")
    field = region.field(net, aircraft=aircraft, surface=rows["surface"][k])
    clean = aircraft.trim(FLIGHT_POINT, "M1b")
    alleviated = aircraft.trim(FLIGHT_POINT, "M1b", region=region, control_points=net)
    # A second path to the study's number: the trim with the MLA net, solved afresh.
    loads = alleviated["section_loads"]
    root = int(np.argmin(np.abs(loads["y"])))
    print(
        f"flight point {FLIGHT_POINT}: root bending moment {loads['mx'][root]:.6e} N m "
        f"re-trimmed with the MLA net, {rows['rbm_nm'][k]:.6e} N m in results.csv"
    )
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.collections import PolyCollection
    except ImportError:
        print("matplotlib is not installed: no figures (pip install ./python[plot])")
        return
    os.makedirs(figures, exist_ok=True)
    mesh = aircraft.mesh()["panels"]
    wing = mesh["surface"] == "wing"
    w = np.zeros(len(mesh["area"]))
    w[field["panels"]["index"]] = field["panels"]["w"]
    outline = mesh["corners"][wing][:, :, :2][:, :, ::-1]  # (y, x): span across, chord down
    figure, axes = plt.subplots(figsize=(9, 3.2))
    patches = PolyCollection(
        outline, array=w[wing], cmap="coolwarm", edgecolors="0.7", linewidths=0.2
    )
    limit = np.max(np.abs(w)) or 1.0
    patches.set_clim(-limit, limit)
    axes.add_collection(patches)
    axes.autoscale()
    axes.invert_yaxis()
    axes.set_aspect("equal")
    axes.set_xlabel("y [m]")
    axes.set_ylabel("x [m]")
    axes.set_title(
        f"Fig. 13a: MLA downwash, flight point {FLIGHT_POINT}, "
        f"RBM -{rows['rbm_reduction_pct'][k]:.1f} %"
    )
    figure.colorbar(patches, ax=axes, label="downwash w/U")
    figure.savefig(
        os.path.join(figures, f"fig13a_mla_downwash_fp{FLIGHT_POINT}.png"),
        dpi=150,
        bbox_inches="tight",
    )
    figure, axes = plt.subplots(figsize=(6, 4))
    for result, label, style in ((clean, "clean", "--"), (alleviated, "with MLA", "-")):
        loads = result["section_loads"]
        right = loads["side"] == "right"
        axes.plot(loads["y"][right], loads["mx"][right] / 1e6, style, label=label)
    axes.set_xlabel("y [m]")
    axes.set_ylabel("bending moment Mx [MN m]")
    axes.set_title(f"Fig. 13b: 2.5 g pull-up, flight point {FLIGHT_POINT}")
    axes.legend()
    figure.savefig(
        os.path.join(figures, f"fig13b_mla_bending_fp{FLIGHT_POINT}.png"),
        dpi=150,
        bbox_inches="tight",
    )
    print(f"figures written to {figures}")


def main(figures="out/python_fig13"):
    with tempfile.TemporaryDirectory(prefix="downwash-example-") as folder:
        full_folder = os.path.join(folder, "full")
        full = downwash.optimise("sweeps/paper.toml", out=full_folder)
        partial = downwash.optimise("sweeps/partial_te.toml")
        table6(full, partial)
        fig13(full, full_folder, figures)
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
