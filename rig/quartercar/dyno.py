"""``quartercar dyno``: the standard damper-dyno test, run on the HydraulicDamper FMU.

A damper dyno strokes the damper sinusoidally with a fixed amplitude ``A`` (``--stroke``, e.g.
50 mm stroke = ±25 mm) at the frequencies ``f = v_peak/(2πA)`` that give a list of peak velocities
``v_peak`` (``--velocities``). At mid-stroke (``s_rel = 0``) the velocity is at its peak and the gas
force is 0 (``f`` is measured from static equilibrium, docs/model.md D11), so the force there is the
damping force at ``±v_peak`` (plus the seal friction, D16): the points of the characteristic
force–velocity diagram. The whole cycle gives the work diagram (force against displacement), whose
area is the energy dissipated per cycle.

The FMU runs in Co-Simulation: ``s_rel = A sin(φ)``, ``v_rel = Aω cos(φ)`` are set at each of
``--points`` communication points per cycle, ``f`` is read, ``fmi2DoStep`` advances; ``--cycles``
cycles are run and the last one is measured (the damper has no memory but its ``energy``, so the
cycles are alike; the last one is what a dyno reports). Rebound (extension, ``v_rel > 0``) gives
``f > 0``.
"""
from __future__ import annotations

import contextlib
import io
import math
import os
from dataclasses import dataclass

import numpy as np

DEFAULT_STROKE = 0.025  # amplitude [m]: the common 50 mm (±25 mm) dyno stroke
DEFAULT_VELOCITIES = (0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.2, 1.5)


class FmuRefused(ValueError):
    """The FMU refused the parameters (its own message)."""


@dataclass
class DynoPoint:
    v_peak: float  # [m/s]
    freq: float  # [Hz]
    f_rebound: float  # f at mid-stroke, v_rel = +v_peak [N]
    f_compression: float  # f at mid-stroke, v_rel = -v_peak [N]
    f_max: float  # largest f over the measured cycle [N]
    f_min: float  # smallest f over the measured cycle [N]
    work: float  # ∮ f ds over the measured cycle (trapezoidal) [J]
    energy: float  # the FMU's energy output gained over the measured cycle [J]
    s: np.ndarray  # the measured cycle: s_rel [m]
    v: np.ndarray  # v_rel [m/s]
    f: np.ndarray  # f [N]


def open_damper(fmu_path: str, params: dict):
    """An FmuDamper with ``params`` (every FMU parameter may be given); :class:`FmuRefused` with the
    FMU's own message if it refuses them."""
    from .fmu_master import FmuDamper
    from .fmu_params import FmuParams
    buf = io.StringIO()
    try:
        with contextlib.redirect_stdout(buf):
            return FmuDamper(fmu_path, FmuParams.make(**params))
    except Exception as e:  # fmpy's FMICallException: the FMU logged why
        raise FmuRefused(_fmu_message(buf.getvalue(), e)) from None


def configure(damper, params: dict):
    """Re-initialise ``damper`` with ``params``; :class:`FmuRefused` with the FMU's message."""
    from .fmu_params import FmuParams
    buf = io.StringIO()
    try:
        with contextlib.redirect_stdout(buf):
            damper.configure(FmuParams.make(**params))
    except Exception as e:
        raise FmuRefused(_fmu_message(buf.getvalue(), e)) from None


def _fmu_message(log: str, exc) -> str:
    lines = [ln.strip() for ln in log.splitlines() if ln.strip()]
    errs = [ln for ln in lines if ln.startswith("[ERROR]")] or lines
    return errs[-1].removeprefix("[ERROR]").strip() if errs else str(exc)


def run(damper, stroke: float, velocities, cycles: int = 3, points: int = 400) -> list[DynoPoint]:
    """The dyno test on a configured :class:`~quartercar.fmu_master.FmuDamper` (re-initialised for
    every velocity, so each starts from time 0 and energy 0)."""
    if points % 2:
        raise ValueError("points per cycle must be even (mid-stroke in compression is a sample)")
    params = damper.params
    read = damper.make_reader(("f", "energy"))
    out = []
    for vp in velocities:
        damper.configure(params)
        omega = vp / stroke
        period = 2 * math.pi / omega
        h = period / points
        k0 = (cycles - 1) * points
        rows = []
        for k in range(cycles * points + 1):
            j = k % points
            if k == cycles * points:
                j = points
            phase = 2 * math.pi * j / points
            # exact zeros and ±1 at the quarter points (mid-stroke is s_rel = 0 exactly)
            if 4 * j % points == 0:
                q = 4 * j // points
                sn, cs = (0.0, 1.0, 0.0, -1.0, 0.0)[q], (1.0, 0.0, -1.0, 0.0, 1.0)[q]
            else:
                sn, cs = math.sin(phase), math.cos(phase)
            s, v = stroke * sn, vp * cs
            damper.force(s, v)
            f, e = read()
            if k >= k0:
                rows.append((s, v, f, e))
            if k < cycles * points:
                damper.do_step(k * h, h)
        a = np.array(rows)
        s, v, f, e = a[:, 0], a[:, 1], a[:, 2], a[:, 3]
        work = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(s)))
        out.append(DynoPoint(vp, omega / (2 * math.pi), float(f[0]), float(f[points // 2]), float(f.max()),
                             float(f.min()), work, float(e[-1] - e[0]), s, v, f))
    return out


def provenance(damper, preset, sets, stroke, velocities, cycles, points) -> list[str]:
    """The comment lines of the dyno CSVs (quartercar.provenance.header): the command, the rig and
    its git commit, the FMU (GUID, model, version, FMI version), the preset, every --set, the stroke
    and the peak velocities."""
    from .provenance import fmu_line, header
    return header("dyno", [
        ("fmu", fmu_line(damper.path)),
        ("preset", preset or "none (the FMU start values)"),
        ("set", "; ".join(sets) if sets else "none"),
        ("stroke amplitude", f"{stroke:g} m (stroke {2 * stroke * 1e3:g} mm peak to peak); {cycles} cycles per "
                             f"velocity, the last measured, {points} points per cycle"),
        ("peak velocities [m/s]", ",".join(f"{v:g}" for v in velocities)),
        ("f", "the FMU's output f, measured from static equilibrium (the static gas preload p0*A_R is not in it, "
              "docs/model.md D11); rebound (extension, v_rel > 0) f > 0"),
    ])


def write_csvs(path: str, pts: list[DynoPoint], header: list[str]) -> str:
    """The characteristic into ``path``, the loops into ``<path stem>_loops.csv``, each with the
    comment lines ``header`` and a units row (quartercar.provenance); returns the latter."""
    from .provenance import write_rows
    stem, _ = os.path.splitext(path)
    loops = stem + "_loops.csv"
    keys = ["v_peak", "freq", "f_rebound", "f_compression", "f_max", "f_min", "work", "energy"]
    write_rows(path, [{k: float(getattr(p, k)) for k in keys} for p in pts], list(header) + [
        "columns: f_rebound/f_compression: f at mid-stroke (s_rel = 0, v_rel = +/-v_peak); f_max/f_min: extremes "
        "over the cycle; work: loop integral of f ds; energy: the FMU's energy output over the cycle"], keys=keys)
    write_rows(loops, [{"v_peak": float(p.v_peak), "s_rel": float(s), "v_rel": float(v), "f": float(f)}
                       for p in pts for s, v, f in zip(p.s, p.v, p.f)],
               list(header) + ["columns: the measured cycle of every peak velocity"],
               keys=["v_peak", "s_rel", "v_rel", "f"])
    return loops


def figure(pts: list[DynoPoint], path: str, title: str) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.8))
    v = np.array([p.v_peak for p in pts])
    a1.plot(v, [p.f_rebound for p in pts], "o-", color="C3", label="rebound (extension)")
    a1.plot(v, [-p.f_compression for p in pts], "s-", color="C0", label="compression (magnitude)")
    a1.set_xlabel("peak velocity [m/s]")
    a1.set_ylabel("force at peak velocity [N]")
    a1.set_title("characteristic (force at mid-stroke)", fontsize=10)
    a1.set_xlim(0, None)
    a1.set_ylim(0, None)
    a1.legend(fontsize=8, loc="upper left")
    cmap = plt.get_cmap("viridis")
    for i, p in enumerate(pts):
        a2.plot(p.s * 1e3, p.f, color=cmap(i / max(1, len(pts) - 1)), lw=1.1, label=f"{p.v_peak:g} m/s")
    a2.set_xlabel("displacement s_rel [mm] (extension > 0)")
    a2.set_ylabel("force f [N] (rebound > 0)")
    a2.set_title("work diagrams (force against displacement)", fontsize=10)
    a2.legend(fontsize=7, ncol=2, loc="upper left")
    a1.grid(True, alpha=0.3)
    return save_sheet(fig, [a2], title, path)


def save_sheet(fig, zero_axes, title: str, path: str) -> str:
    """Finish and write a two-panel sheet (dyno, fit): a grid and zero lines on ``zero_axes``,
    the title; the folder made; the figure closed. Returns the path."""
    import matplotlib.pyplot as plt
    for a in zero_axes:
        a.grid(True, alpha=0.3)
        a.axhline(0, color="0.5", lw=0.5)
        a.axvline(0, color="0.5", lw=0.5)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
