"""Figures of the paper's Results section (matplotlib, Agg backend) and their CSV data."""
from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .damper_ref import DamperParams  # noqa: E402
from .sweep import Case, conventional, modified, by_case  # noqa: E402

FMAX_DEFAULT = 20.0

# --------------------------------------------------------------------------- the cases
def sdof_cases(overrides=None):
    o = overrides or {}
    return [Case("sdof_conv_n2", conventional(2, **o), "sdof", label="conventional (n=2)"),
            Case("sdof_mod_nu0.7", modified(2, 0.7, **o), "sdof", label="modified ν=0.7"),
            Case("sdof_mod_nu1.0", modified(2, 1.0, **o), "sdof", label="modified ν=1.0"),
            Case("sdof_mod_nu1.3", modified(2, 1.3, **o), "sdof", label="modified ν=1.3")]


def quartercar_cases(overrides=None, vehicle=()):
    o = overrides or {}
    v = tuple(vehicle)
    return [Case("qc_conv_n2", conventional(2, **o), "quartercar", v, "conventional n=2"),
            Case("qc_conv_n4", conventional(4, **o), "quartercar", v, "conventional n=4"),
            Case("qc_mod_n2_nu0.7", modified(2, 0.7, **o), "quartercar", v, "modified n=2, ν=0.7"),
            Case("qc_mod_n2_nu1.0", modified(2, 1.0, **o), "quartercar", v, "modified n=2, ν=1.0"),
            Case("qc_mod_n2_nu1.5", modified(2, 1.5, **o), "quartercar", v, "modified n=2, ν=1.5")]


def bump_cases(overrides=None):
    o = overrides or {}
    return [Case("bump_conv_n2", conventional(2, **o), label="conventional n=2"),
            Case("bump_mod_n2_nu1.0", modified(2, 1.0, **o), label="modified n=2, ν=1"),
            Case("bump_conv_n6", conventional(6, **o), label="conventional n=6"),
            Case("bump_mod_n6_nu1.0", modified(6, 1.0, **o), label="modified n=6, ν=1")]


FIGURES = {
    # name: (kind, cases, quantity)
    "fig03": ("sdof", ["sdof_conv_n2", "sdof_mod_nu0.7", "sdof_mod_nu1.0", "sdof_mod_nu1.3"], "p12"),
    "fig04": ("sdof", ["sdof_conv_n2", "sdof_mod_nu0.7", "sdof_mod_nu1.0", "sdof_mod_nu1.3"], "beta"),
    "fig06": ("quartercar", ["qc_conv_n2", "qc_mod_n2_nu1.0"], "vel"),
    "fig07": ("quartercar", ["qc_conv_n2", "qc_conv_n4", "qc_mod_n2_nu1.0"], "disp"),
    "fig08": ("quartercar", ["qc_mod_n2_nu0.7", "qc_mod_n2_nu1.0", "qc_mod_n2_nu1.5"], "vel"),
    "fig10": ("bump", ["bump_conv_n2", "bump_mod_n2_nu1.0"], "x"),
    "fig11": ("bump", ["bump_conv_n2", "bump_mod_n2_nu1.0"], "xd"),
    "fig12": ("bump", ["bump_conv_n2", "bump_mod_n2_nu1.0"], "x1"),
    "fig13": ("bump", ["bump_conv_n6", "bump_mod_n6_nu1.0"], "x"),
    "fig_fv": ("fv", [], "f_damp"),
}

FILENAMES = {
    "fig03": "fig03_p12_sdof.png",
    "fig04": "fig04_beta_sdof.png",
    "fig06": "fig06_velocity_transmissibility.png",
    "fig07": "fig07_displacement_transmissibility.png",
    "fig08": "fig08_velocity_transmissibility_nu.png",
    "fig10": "fig10_bump_sprung_displacement.png",
    "fig11": "fig11_bump_sprung_velocity.png",
    "fig12": "fig12_bump_unsprung_displacement.png",
    "fig13": "fig13_bump_sprung_displacement_n6.png",
    "fig_fv": "fig_force_velocity.png",
}

STYLES = ["-", "--", "-.", ":", (0, (5, 1, 1, 1))]
COLORS = ["k", "tab:red", "tab:blue", "tab:green", "tab:purple"]


def log_ticks(ax, which="both"):
    """Readable ticks on log axes: labels at 1, 2, 5 x 10^k (plain numbers, not only the decades),
    fewer when the axis spans many decades."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    def fmt(v, _pos):
        return f"{v:g}"
    for axis, scale in (("x", ax.get_xscale()), ("y", ax.get_yscale())):
        if scale != "log" or which not in (axis, "both"):
            continue
        a = ax.xaxis if axis == "x" else ax.yaxis
        lo, hi = (ax.get_xlim() if axis == "x" else ax.get_ylim())
        decades = np.log10(max(hi, lo) / max(min(hi, lo), 1e-300))
        subs = (1.0, 2.0, 5.0) if decades <= 3.5 else (1.0,)
        a.set_major_locator(LogLocator(base=10, subs=subs))
        a.set_major_formatter(FuncFormatter(fmt))
        a.set_minor_formatter(NullFormatter())


def _freq_axes(ax, fmin, fmax):
    ax.set_xscale("log")
    ax.set_xlim(fmin, fmax)
    ax.set_xlabel("excitation frequency [Hz]")
    ax.grid(True, which="both", alpha=0.3)


def _plot_rows(ax, rows, key, color, style, label, fund_key=None):
    f = np.array([r["freq_hz"] for r in rows])
    y = np.array([r[key] for r in rows])
    steady = np.array([bool(r["steady"]) for r in rows])
    ax.plot(f, y, linestyle=style, color=color, label=label)
    if fund_key:
        ax.plot(f, [r[fund_key] for r in rows], linestyle=":", color=color, lw=0.8, alpha=0.8)
    if (~steady).any():
        ax.plot(f[~steady], y[~steady], "o", mfc="none", color=color, ms=5)


def _save(fig, name, out_dir, dpi):
    """Lay out, write FILENAMES[name] into out_dir, close; returns the path."""
    fig.tight_layout()
    path = os.path.join(out_dir, FILENAMES[name])
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def sweep_figure(name, rows, out_dir, fmin=0.5, fmax=FMAX_DEFAULT, dpi=130):
    kind, cases, qty = FIGURES[name]
    bc = by_case(rows)
    fig, ax = plt.subplots(figsize=(7, 4.6))
    any_unsteady = False
    failed = []
    for i, cname in enumerate(cases):
        if cname not in bc:
            continue
        rr = bc[cname]
        lab = rr[0]["label"]
        failed += [f"{lab} {r['freq_hz']:g} Hz" for r in rr if str(r["status"]).startswith("failed")]
        any_unsteady |= any(not r["steady"] and not str(r["status"]).startswith("failed") for r in rr)
        if qty == "p12":
            _plot_rows(ax, rr, "p12_amp", COLORS[i], STYLES[i], lab)
        elif qty == "beta":
            _plot_rows(ax, rr, "beta_peak", COLORS[i], STYLES[i], lab, fund_key="beta_eq")
        elif qty == "vel":
            _plot_rows(ax, rr, "T_vel_peak", COLORS[i], STYLES[i], lab, fund_key="T_vel")
        elif qty == "disp":
            _plot_rows(ax, rr, "T_disp_peak", COLORS[i], STYLES[i], lab, fund_key="T_disp")
    _freq_axes(ax, fmin, fmax)
    ax.set_yscale("log")
    titles = {
        "fig03": ("p12 amplitude [Pa]", "Fig. 3 - base-excited SDOF: piston pressure differential"),
        "fig04": ("damping parameter β [-]", "Fig. 4 - base-excited SDOF: damping parameter"),
        "fig06": ("sprung-mass velocity transmissibility [-]", "Fig. 6 - velocity transmissibility"),
        "fig07": ("sprung-mass displacement transmissibility [-]", "Fig. 7 - displacement transmissibility"),
        "fig08": ("sprung-mass velocity transmissibility [-]", "Fig. 8 - velocity transmissibility, modified n=2"),
    }
    ylab, title = titles[name]
    ax.set_ylabel(ylab)
    ax.set_title(title, fontsize=10)
    note = {"beta": "solid/dashed: β at peak |v_rel| (eq. 12); dotted: energy-equivalent β",
            "vel": "lines: peak amplitude; dotted: fundamental (Fourier) amplitude",
            "disp": "lines: peak amplitude; dotted: fundamental (Fourier) amplitude",
            "p12": "peak |p12| of the steady state (FMU output)"}[qty]
    if any_unsteady:
        note += "\nopen circles: no steady response (not steady within the time limit, or bottomed out)"
    if failed:
        note += "\nFAILED (not drawn): " + ", ".join(failed)
    ax.text(0.01, 0.01, note, transform=ax.transAxes, fontsize=7, va="bottom", alpha=0.8)
    ax.legend(fontsize=8)
    log_ticks(ax)
    return _save(fig, name, out_dir, dpi)


def bump_figure(name, bumps, out_dir, t_max=3.0, dpi=130):
    """bumps: dict case name -> (label, TransientResult)."""
    kind, cases, qty = FIGURES[name]
    col = {"x": 0, "xd": 1, "x1": 2}[qty]
    fig, ax = plt.subplots(figsize=(7, 4.6))
    first = None
    for i, cname in enumerate(cases):
        if cname not in bumps:
            continue
        lab, r = bumps[cname]
        first = first or r
        ax.plot(r.t, r.y[:, col], STYLES[i], color=COLORS[i], label=lab)
    if first is not None and qty in ("x", "x1"):
        ax.plot(first.t, first.x_i, color="0.6", lw=1.0, label="bump input x_i")
    ax.set_xlim(0, t_max)
    ax.set_xlabel("time [s]")
    ylab = {"x": "sprung displacement x [m]", "xd": "sprung velocity dx/dt [m/s]",
            "x1": "unsprung displacement x1 [m]"}[qty]
    ax.set_ylabel(ylab)
    titles = {"fig10": "Fig. 10 - bump: sprung-mass displacement (n=2)",
              "fig11": "Fig. 11 - bump: sprung-mass velocity (n=2)",
              "fig12": "Fig. 12 - bump: unsprung-mass displacement (n=2)",
              "fig13": "Fig. 13 - bump: sprung-mass displacement (n=6)"}
    ax.set_title(titles[name], fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, name, out_dir, dpi)


def force_velocity_data(fmu_path, overrides=None, v_max=0.05, n=801):
    """f_damp(v_rel) from the FMU for conventional and modified dampers (s_rel = 0)."""
    from .sweep import _damper
    o = overrides or {}
    cases = [("conventional n=2", conventional(2, **o)), ("modified n=2, ν=0.7", modified(2, 0.7, **o)),
             ("modified n=2, ν=1.0", modified(2, 1.0, **o)), ("modified n=2, ν=1.5", modified(2, 1.5, **o))]
    v = np.concatenate([-np.geomspace(2.0, 1e-5, n // 2), [0.0], np.geomspace(1e-5, 2.0, n // 2)])
    v = np.union1d(v, np.linspace(-v_max, v_max, n))
    out = {"v_rel": v}
    for lab, p in cases:
        d = _damper(fmu_path, p)
        read = d.make_reader(("f_damp",))
        fd = []
        for vi in v:
            d.force(0.0, float(vi))
            fd.append(read()[0])
        out[lab] = np.array(fd)
    return out


def force_velocity_figure(data, out_dir, v_max=0.05, dpi=130):
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.4))
    v = data["v_rel"]
    m = np.abs(v) <= v_max
    for i, lab in enumerate([k for k in data if k != "v_rel"]):
        a1.plot(v[m], data[lab][m], STYLES[i], color=COLORS[i], label=lab)
        pos = v > 0
        a2.loglog(v[pos], data[lab][pos], STYLES[i], color=COLORS[i], label=lab)
    a1.set_ylim(-120, 120)
    a1.set_xlabel("relative velocity v_rel [m/s]")
    a1.set_ylabel("damping force f_damp [N]")
    a1.set_title("force-velocity characteristic (FMU)", fontsize=10)
    a2.set_xlabel("v_rel [m/s] (extension)")
    a2.set_ylabel("f_damp [N]")
    a2.set_title("log-log: v|v| law; relief caps the piston part (default split form)", fontsize=10)
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    log_ticks(a2)
    return _save(fig, "fig_fv", out_dir, dpi)
