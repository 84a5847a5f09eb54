"""Full-car figures: seat-acceleration PSD, KPIs against speed, comfort / road-holding trade-off,
and the response to a discrete road event."""
from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .figures import COLORS, STYLES, log_ticks  # noqa: E402

FILES = {"psd": "vehicle_accel_psd.png", "speed": "vehicle_kpi_speed.png", "tradeoff": "vehicle_tradeoff.png",
         "event": "vehicle_pothole.png"}


def _save(fig, out_dir, key, dpi=130, rect=None):
    fig.tight_layout(rect=rect)
    path = os.path.join(out_dir, FILES[key])
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def psd_figure(rows, out_dir, title=""):
    """rows with '_psd' = (f, P) of the seat vertical acceleration."""
    from .kpi import wk_gain
    fig, ax = plt.subplots(figsize=(7, 4.6))
    pmax = max(float(np.max(r["_psd"][1])) for r in rows)
    ax.set_ylim(pmax * 1e-6, pmax * 3)
    for i, r in enumerate(rows):
        f, P = r["_psd"]
        m = f > 0
        ax.loglog(f[m], P[m], linestyle=STYLES[i % 5], color=COLORS[i % 5],
                  label=f"{r['label']} (a_wz {r['a_wz']:.2f} m/s²)")
    ax2 = ax.twinx()
    fw = np.geomspace(0.3, 80, 200)
    ax2.semilogx(fw, wk_gain(fw), color="0.6", lw=0.8)
    ax2.set_ylabel("W_k weighting |W_k(f)| (grey)", color="0.4")
    ax2.set_ylim(0, 1.2)
    ax.set_xlim(0.3, 80)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD of seat vertical acceleration [(m/s²)²/Hz]")
    ax.set_title(title or "Full car: seat vertical acceleration PSD", fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    log_ticks(ax, "x")
    return _save(fig, out_dir, "psd")


def speed_figure(rows, out_dir, title=""):
    by = {}
    for r in rows:
        by.setdefault(r["case"], []).append(r)
    fig, axs = plt.subplots(2, 2, figsize=(10, 7))
    panels = [("a_wz", "a_wz (ISO 2631-1 W_k) [m/s²]"), ("tyre_load_rms_rel_max", "dyn. tyre load RMS / static (worst corner)"),
              ("travel_rms_max", "suspension travel RMS [m] (worst corner)"), ("pitch_acc_rms", "pitch acceleration RMS [rad/s²]")]
    for ax, (key, lab) in zip(axs.ravel(), panels):
        for i, (c, rr) in enumerate(by.items()):
            rr = sorted(rr, key=lambda r: r["speed"])
            ax.errorbar([r["speed"] * 3.6 for r in rr], [r[key] for r in rr], yerr=[_std(r, key) for r in rr],
                        marker="o", ms=3, capsize=2, elinewidth=0.6, linestyle=STYLES[i % 5], color=COLORS[i % 5],
                        label=rr[0]["label"])
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel(lab, fontsize=8)
        ax.grid(True, alpha=0.3)
    return _legend_below(fig, axs[0, 0], (title or "Full car: KPIs against speed") + " (bars: ±1 std over the seeds)",
                         9, out_dir, "speed")


def _legend_below(fig, ax, title, title_size, out_dir, key):
    """One legend (``ax``'s entries) for all panels, below them: inside a panel it covers its curves."""
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=7, frameon=False)
    fig.suptitle(title, fontsize=title_size)
    return _save(fig, out_dir, key, rect=(0, 0.02 + 0.022 * ((len(labels) + 1) // 2), 1, 0.97))


def _place_labels(ax, labels, fontsize=6):
    """Point labels that do not pile on one another: each label goes to the first of a ring of
    offsets around its point whose box overlaps no label placed before (in display space)."""
    fig = ax.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    placed = []
    offsets = [(4, 2), (4, -8), (-4, 2), (-4, -8), (4, 10), (-4, 10), (4, -16), (-4, -16), (12, 2), (-12, 2)]
    for x, y, txt, color in sorted(labels, key=lambda L: (L[1], L[0])):
        for dx, dy in offsets:
            t = ax.annotate(txt, (x, y), fontsize=fontsize, xytext=(dx, dy), textcoords="offset points", color=color,
                            ha="left" if dx > 0 else "right")
            bb = t.get_window_extent(renderer).expanded(1.05, 1.1)
            if not any(bb.overlaps(p) for p in placed):
                placed.append(bb)
                break
            t.remove()
        else:  # crowded everywhere: the first offset, with a leader line
            t = ax.annotate(txt, (x, y), fontsize=fontsize, xytext=offsets[0], textcoords="offset points",
                            color=color, arrowprops=dict(arrowstyle="-", lw=0.4, color=color))
            placed.append(t.get_window_extent(renderer))


def _std(r, key):
    v = r.get(f"{key}_std", float("nan"))
    return v if isinstance(v, float) and np.isfinite(v) else 0.0


def tradeoff_figure(rows, out_dir, title=""):
    """One point per damper setting (mean over the road seeds, bars: their standard deviation);
    relief valves off, on in the split form (D7), on in the paper's eq. (11) form; each valve point
    labelled with its front corner's opening forces (rebound/compression)."""
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    marks = {(False, False): ("s", "k", "relief valves off (conventional)"),
             (True, True): ("o", "tab:blue", "relief valves on, split relief (D7)"),
             (True, False): ("^", "tab:red", "relief valves on, paper eq. (11) form")}
    seen = set()
    labels = []
    for r in rows:
        relief = r["relief"] in (True, "True")
        key = (relief, relief and r["reliefSplit"] in (True, "True"))
        m, c, lab = marks[key]
        x, y = r["tyre_load_rms_rel_max"], r["a_wz"]
        ax.errorbar(x, y, xerr=_std(r, "tyre_load_rms_rel_max"), yerr=_std(r, "a_wz"), fmt=m, color=c,
                    mfc="none" if key == (True, False) else c, ms=6, elinewidth=0.6, capsize=2,
                    label=None if key in seen else lab)
        seen.add(key)
        txt = r["relief_limit"].replace("valves open at ", "") if relief else "off"
        labels.append((x, y, txt, c))
    _place_labels(ax, labels)
    ax.set_xlabel("road holding: dynamic tyre load RMS / static load (worst corner) [-]")
    ax.set_ylabel("comfort: a_wz, ISO 2631-1 W_k-weighted RMS seat acceleration [m/s²]")
    ax.set_title(title or "Comfort / road-holding trade-off over damper settings", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, title="points: front valves open at rebound/compression force", title_fontsize=7)
    ax.text(0.01, 0.01, "lower left is better; bars: ±1 standard deviation over the road seeds",
            transform=ax.transAxes, fontsize=7, alpha=0.7)
    return _save(fig, out_dir, "tradeoff")


def event_figure(results, out_dir, title=""):
    """results: [(label, VehicleResult)]: heave/pitch/roll and the tyre loads."""
    fig, axs = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for i, (lab, r) in enumerate(results):
        st, col = STYLES[i % 5], COLORS[i % 5]
        axs[0, 0].plot(r.t, r.y[:, 0] * 1e3, st, color=col, label=lab)
        axs[0, 1].plot(r.t, np.degrees(r.y[:, 1]), st, color=col, label=f"{lab}: pitch")
        if not r.car.half:
            axs[0, 1].plot(r.t, np.degrees(r.y[:, 2]), st, color=col, lw=0.7, alpha=0.6)
        for j, c in enumerate(r.corner_names[:1] + r.corner_names[2:3]):
            jj = r.corner_names.index(c)
            axs[1, 0].plot(r.t, (r.f_static[jj] + r.f_tyre[:, jj]) / 1e3, st, color=col, lw=1.0 if j == 0 else 0.6,
                           label=f"{lab}: {c}")
        axs[1, 1].plot(r.t, r.s_rel[:, 0] * 1e3, st, color=col, label=f"{lab}: FL")
    axs[0, 0].set_ylabel("body heave z [mm]")
    axs[0, 1].set_ylabel("pitch (thick), roll (thin) [deg]")
    axs[1, 0].set_ylabel("tyre load FL (thick), RL (thin) [kN]")
    axs[1, 1].set_ylabel("suspension travel FL [mm]")
    for ax in axs.ravel():
        ax.grid(True, alpha=0.3)
    for ax in axs[1]:
        ax.set_xlabel("time [s]")
    return _legend_below(fig, axs[0, 0], title or "Full car over a pothole (left track)", 10, out_dir, "event")
