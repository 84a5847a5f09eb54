"""Force-velocity curves of the damper presets (presets/*.ssv), simulated with fmpy.

    .venv/bin/python scripts/plot_presets.py [--fmu target/fmu/HydraulicDamper.fmu] [--out results]

Writes OUT/presets_force_velocity.png and OUT/presets_force_velocity.csv (v_rel and f_damp of
every preset). Each preset is applied as fmpy start_values; the FMU is driven with a slow velocity
ramp from -1 to +1 m/s at s_rel = 0 (the damping force f_damp does not depend on s_rel) and the
curves are the FMU's outputs. README.md shows a copy in docs/figures/.
"""
from __future__ import annotations

import argparse
import csv
import os
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import fmpy  # noqa: E402
import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "rig"))
from quartercar.presets import list_presets, load_preset  # noqa: E402

V_MAX = 1.0
N_STEPS = 4000


def force_velocity(fmu, start_values):
    """(v_rel, f_damp) along a linear velocity ramp -V_MAX .. +V_MAX (one FMU step per point)."""
    t_end = 1.0
    h = t_end / N_STEPS
    table = np.array([(0.0, 0.0, -V_MAX), (t_end, 0.0, V_MAX)],
                     dtype=[("time", float), ("s_rel", float), ("v_rel", float)])
    res = fmpy.simulate_fmu(str(fmu), start_time=0.0, stop_time=t_end, step_size=h, output_interval=h,
                            input=table, start_values=start_values, output=["v_rel", "f_damp"])
    return res["v_rel"], res["f_damp"]


#: curves closer than this fraction of a panel's y-range everywhere in its x-range are drawn on one another
COINCIDE = 0.01


def coinciding(lines, x_range, y_span):
    """Groups (of two or more) of the labelled lines that differ nowhere in x_range by more than
    COINCIDE * y_span."""
    groups = []
    for line in lines:
        x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
        m = (x >= x_range[0]) & (x <= x_range[1])
        for g in groups:
            x0, y0 = np.asarray(g[0].get_xdata(), float), np.asarray(g[0].get_ydata(), float)
            if len(x0) == len(x) and np.allclose(x0, x) and np.max(np.abs(y[m] - y0[m])) <= COINCIDE * y_span:
                g.append(line)
                break
        else:
            groups.append([line])
    return [g for g in groups if len(g) > 1]


def mark_coinciding(ax):
    """A legend entry (no line) naming the curves of the panel that lie on one another."""
    lines = [ln for ln in ax.get_lines() if not ln.get_label().startswith("_") and len(ln.get_xdata()) > 2]
    lo, hi = ax.get_ylim()
    for g in coinciding(lines, ax.get_xlim(), hi - lo):
        labels = [ln.get_label() for ln in g]
        head = os.path.commonprefix(labels)  # paper_modified_nu0.7, ...1.0, ...1.5 -> "paper_modified_nu"
        names = head + ", ".join(lab[len(head):] for lab in labels)
        ax.plot([], [], " ", label=f"{names} coincide here\n(within {COINCIDE:.0%} of the axis; see the zoom)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "HydraulicDamper.fmu"))
    ap.add_argument("--out", default=str(ROOT / "results"))
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    curves = {name: force_velocity(args.fmu, load_preset(name)) for name in list_presets()}
    with open(out / "presets_force_velocity.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["preset", "v_rel_m_per_s", "f_damp_N"])
        for name, (v, fd) in curves.items():
            for a, b in zip(v, fd):
                w.writerow([name, repr(float(a)), repr(float(b))])

    conv = [n for n in curves if n.startswith("paper_conventional")]
    mod = [n for n in curves if n.startswith("paper_modified")]
    car = [n for n in curves if n.startswith("car")]
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    for n in conv:
        v, fd = curves[n]
        ax[0, 0].plot(v, fd / 1e3, label=n)
    ax[0, 0].set_title("paper, conventional (relief = false)", fontsize=10)
    ax[0, 0].set_ylabel("f_damp [kN]")
    for n in mod:
        v, fd = curves[n]
        ax[0, 1].plot(v, fd, label=n)
        ax[1, 0].plot(v, fd, label=n)
    # For comparison: the paper's eq. (11) as printed (reliefSplit = false) caps the whole force.
    v, fd = force_velocity(args.fmu, dict(load_preset("paper_modified_nu1.0"), reliefSplit=False))
    for a in (ax[0, 1], ax[1, 0]):
        a.plot(v, fd, "k--", lw=1, label="paper_modified_nu1.0 with reliefSplit = false (eq. 11)")
    ax[0, 1].set_title("paper, modified (n = 2, split relief form)", fontsize=10)
    ax[1, 0].set_title("paper, modified: the relief knees (zoom)", fontsize=10)
    ax[1, 0].set_xlim(-0.05, 0.05)
    ax[1, 0].set_ylim(-60, 60)
    style = {"car_front": ("k", 1.5), "car_rear": ("C2", 1.5), "car_front_symmetric": ("0.6", 1.0)}
    for n in car:
        v, fd = curves[n]
        col, lw = style.get(n, ("C4", 1.0))
        ax[1, 1].plot(v, fd, label=n, color=col, lw=lw)
        if n != "car_front":
            continue
        # the front damper: its forces at the reference velocities, both directions
        for vv in (0.1, 0.5, 1.0, -0.1, -0.5, -1.0):
            fv = float(np.interp(vv, v, fd))
            ax[1, 1].plot([vv], [fv], "o", color="C3")
            ax[1, 1].annotate(f"{fv:.0f} N at {vv:g} m/s", (vv, fv), textcoords="offset points",
                              xytext=(8 if vv < 0 else (-10 if vv < 0.2 else -110), 6 if vv > 0 else -12),
                              fontsize=8)
    ax[1, 1].set_title("car-sized: car_front, car_rear (linear, then digressive)",
                       fontsize=10)
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        a.axhline(0, color="0.5", lw=0.5)
        a.axvline(0, color="0.5", lw=0.5)
        a.set_xlabel("v_rel [m/s] (extension > 0)")
        mark_coinciding(a)
        a.legend(fontsize=8, loc="upper left")
    for a in (ax[0, 1], ax[1, 0], ax[1, 1]):
        a.set_ylabel("f_damp [N]")
    fig.suptitle("Force-velocity curves of the presets (presets/*.ssv), from the FMU via fmpy")
    fig.tight_layout()
    path = out / "presets_force_velocity.png"
    fig.savefig(path, dpi=110)
    print(f"wrote {path} and {out / 'presets_force_velocity.csv'}")


if __name__ == "__main__":
    main()
