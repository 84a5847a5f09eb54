"""``quartercar fit``: damping parameters of the FMU fitted to a measured force–velocity curve.

The data are points ``(v, F)`` of a dyno characteristic (``v`` [m/s], ``F`` [N], both signed:
rebound, ``v > 0``, has ``F > 0``), the force at mid-stroke, where the gas force is 0. For each
direction ``d`` the fit sets the terms of docs/model.md (D15, D16) that shape that direction's
curve, with the relief valves set by their opening force (``reliefSetting = 3``):

- ``c_ls_d``: the low-speed (laminar) damping, the slope at v = 0;
- ``a1_scale_d``: the piston orifice term (the quadratic part below the valve opening), between a
  thousandth of the base area and orifices taking half the piston face (``n·a1·s ≤ A_P/2``);
- ``a2_scale_d``: the foot orifice term (its quadratic part keeps acting above the opening), in the
  split relief form (``reliefSplit = true``) only (up to ``a2·s ≤ A_R/2``); in the eq. (11) form it only changes λ, which
  ``a1_scale_d`` already covers, so it stays at the base value there;
- ``F_relief_d``: the opening force (the knee);
- ``c_hs_d``: the blow-off slope above the knee, as a fraction of the largest slope the FMU accepts
  (the closed-valve slope at the opening, D16).

Everything else (geometry, oil, gas spring, seal friction, the relief form) comes from the base
parameters: the FMU's start values < ``--preset`` < ``--set``. The model's force is the FMU's:
every candidate is set on the FMU and its output ``f`` at ``s_rel = 0`` is compared with the data
(scipy's bounded least squares on the relative errors ``(f − F)/|F|``, from several starting
points: one per candidate knee). The printed errors are the FMU's at the fitted parameters.
"""
from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass

import numpy as np

DIRS = ("rebound", "compression")
FITTED_NAMES = ("relief", "reliefSetting") + tuple(
    f"{k}_{d}" for d in DIRS for k in ("c_ls", "a1_scale", "a2_scale", "F_relief", "c_hs"))
T_MAX = 0.99  # c_hs at most this fraction of the FMU's bound (the bound is computed, not the FMU's)


class CurveError(ValueError):
    pass


class FitError(ValueError):
    pass


def read_curve(path: str):
    """(v, F) arrays of a CSV with the columns ``v`` and ``F`` (other columns ignored, ``#`` lines
    skipped); :class:`CurveError` naming the file, row and value for anything else."""
    try:
        fh = open(path, newline="")
    except OSError as e:
        raise CurveError(f"--data {path}: cannot read ({e.strerror})") from None
    with fh:
        lines = [ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    rows = list(csv.reader(lines))
    if not rows:
        raise CurveError(f"--data {path}: empty; expected a header with columns v [m/s] and F [N]")
    head = [h.strip() for h in rows[0]]
    if "v" not in head or "F" not in head:
        raise CurveError(f"--data {path}: header {','.join(head)!r} lacks the columns v [m/s] and F [N]")
    iv, iF = head.index("v"), head.index("F")
    v, F = [], []
    for n, r in enumerate(rows[1:], start=2):
        try:
            a, b = float(r[iv]), float(r[iF])
        except (IndexError, ValueError):
            raise CurveError(f"--data {path}: data row {n - 1} {','.join(r)!r}: v and F must be numbers") from None
        if not (math.isfinite(a) and math.isfinite(b)):
            raise CurveError(f"--data {path}: data row {n - 1}: v = {r[iv]}, F = {r[iF]}: not finite")
        if a == 0:
            raise CurveError(f"--data {path}: data row {n - 1}: v = 0; the fit needs v != 0 (rebound v > 0, "
                             "compression v < 0: the relative error is undefined at F = 0)")
        if b == 0 or (b > 0) != (a > 0):
            raise CurveError(f"--data {path}: data row {n - 1}: v = {a:g}, F = {b:g}; F must be non-zero and of "
                             "the sign of v (rebound v > 0, F > 0; compression v < 0, F < 0)")
        v.append(a)
        F.append(b)
    return np.array(v), np.array(F)


# --------------------------------------------------------------------------- the force law (D15, D16)
def _coefficients(p, d):
    """c_d (eq. 3), Q_foot = A_R·λ_d·c_d (the foot orifice's quadratic force coefficient), α_d."""
    a1 = p["a1"] * p[f"a1_scale_{d}"]
    a2 = p["a2"] * p[f"a2_scale_{d}"]
    c = p["rho"] / (2 * p["n"] ** 2 * p["Cd1"] ** 2) * (p["A_P"] / a1) ** 2
    c_foot = p["rho"] / (2 * p["Cd2"] ** 2) * (p["A_R"] / a2) ** 2   # λ_d·c_d
    alpha = p["A_P"] + c_foot / c * p["A_R"]
    return c, p["A_R"] * c_foot, alpha


def c_hs_max(p, d):
    """The largest blow-off slope the FMU accepts (docs/model.md D16): A_P (split) or α (eq. 11)
    times 2c_d·v_open + c_ls/α, with the opening force F_relief_d (reliefSetting = 3)."""
    c, _, alpha = _coefficients(p, d)
    b = p[f"c_ls_{d}"] / alpha
    po = p[f"F_relief_{d}"] / alpha
    vo = 2 * po / (b + math.sqrt(b * b + 4 * c * po))
    return (p["A_P"] if p["reliefSplit"] else alpha) * (2 * c * vo + b)


@dataclass
class FitResult:
    params: dict  # every FMU parameter, fitted ones included
    v: np.ndarray
    F: np.ndarray  # data
    f: np.ndarray  # the FMU's f at (0, v) with params
    rel: np.ndarray  # (f - F)/|F|
    rms: float
    fitted: dict  # direction -> {name: value}
    curve: tuple  # (v, f) on a fine grid, the FMU's


class _Evaluator:
    def __init__(self, fmu, base):
        from .dyno import open_damper
        self.d = open_damper(fmu, base)
        self.n = 0

    def forces(self, params, v):
        from .dyno import configure
        configure(self.d, params)
        self.n += 1
        return np.array([self.d.force(0.0, float(x)) for x in v])


def _free(p, d):
    names = ["c_ls", "a1_scale", "F_relief", "c_hs"]
    if p["reliefSplit"]:
        names.insert(2, "a2_scale")
    return [f"{k}_{d}" for k in names]


def _unpack(x, base, d):
    p = dict(base)
    p[f"c_ls_{d}"] = 1000.0 * x[0]
    p[f"a1_scale_{d}"] = math.exp(x[1])
    i = 2
    if p["reliefSplit"]:
        p[f"a2_scale_{d}"] = math.exp(x[2])
        i = 3
    p[f"F_relief_{d}"] = math.exp(x[i])
    p[f"c_hs_{d}"] = 0.0
    p[f"c_hs_{d}"] = x[i + 1] * c_hs_max(p, d)
    return p


def _starts(base, d, u, F):
    """Starting points: one per candidate knee (each data velocity but the extremes)."""
    split = base["reliefSplit"]
    c0, qf0, _ = _coefficients(dict(base, **{f"a1_scale_{d}": 1.0, f"a2_scale_{d}": 1.0}), d)
    ap = base["A_P"]
    out = []
    for j in range(1, len(u) - 1):
        below = slice(0, j + 1)
        # F ≈ c_ls·u + Q·u² below the knee (least squares on the relative error, both ≥ 0)
        A = np.column_stack([u[below], u[below] ** 2]) / F[below, None]
        sol, *_ = np.linalg.lstsq(A, np.ones(j + 1), rcond=None)
        cls, Q = max(sol[0], 0.0), max(sol[1], 1e-6 * F[j] / u[j] ** 2)
        if sol[0] < 0:
            cls, Q = 0.0, float(np.mean(F[below] / u[below] ** 2))
        Fo = cls * u[j] + Q * u[j] ** 2
        above = slice(j, len(u))
        slope = max(np.polyfit(u[above], F[above], 1)[0], 0.0) if len(u) - j > 1 else 0.0
        if split:   # a small foot orifice term to start with: a tenth of the slope above the knee
            qf = max(min(0.05 * Q, 0.1 * slope / max(u[-1], 1e-9)), 1e-9 * Q)
            s2 = math.sqrt(qf0 / qf)
        else:       # the base foot orifice
            s2 = base[f"a2_scale_{d}"]
            qf = qf0 / s2 ** 2
        s1 = math.sqrt(ap * c0 / max(Q - qf, 1e-3 * Q))   # Q = A_P·c_d + Q_foot, c_d = c0/s1²
        x = [cls / 1000.0, math.log(s1)] + ([math.log(s2)] if split else [])
        x += [math.log(max(Fo, 1e-6)), 0.3]
        out.append(np.array(x))
    return out


def _fit_direction(ev, base, d, v, F):
    from scipy.optimize import least_squares
    from .dyno import FmuRefused
    order = np.argsort(np.abs(v))
    v, F = v[order], F[order]
    u, Fa = np.abs(v), np.abs(F)

    def resid(x):
        p = _unpack(x, base, d)
        try:
            f = ev.forces(p, v)
        except FmuRefused:
            return np.full(len(v), 1e3)
        return (f - F) / Fa

    split = base["reliefSplit"]
    # orifice scales: from a thousandth of the base area up to orifices that take half the face they
    # pass through (n·a1·s1 <= A_P/2, a2·s2 <= A_R/2): larger ones would not be orifices
    s1_max = base["A_P"] / (2 * base["n"] * base["a1"])
    s2_max = base["A_R"] / (2 * base["a2"])
    lo = [0.0, math.log(1e-3)] + ([math.log(1e-3)] if split else []) + [math.log(1e-3 * Fa.max()), 0.0]
    hi = ([1e3, math.log(s1_max)] + ([math.log(s2_max)] if split else [])
          + [math.log(1e3 * Fa.max()), T_MAX])
    if s1_max <= 1e-3 or (split and s2_max <= 1e-3):
        raise FitError(f"the base orifices are larger than half the piston or rod face (a1 = {base['a1']:g} m2, "
                       f"a2 = {base['a2']:g} m2); choose another --preset / --set")
    best = None
    for x0 in _starts(base, d, u, Fa):
        x0 = np.clip(x0, np.array(lo) + 1e-9, np.array(hi) - 1e-9)
        r = least_squares(resid, x0, bounds=(lo, hi), x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12,
                          max_nfev=400)
        if best is None or r.cost < best.cost:
            best = r
    p = _unpack(best.x, base, d)
    return p, {k: p[k] for k in _free(p, d)}


def fit(fmu: str, base: dict, data) -> FitResult:
    v, F = data
    base = dict(base, relief=True, reliefSetting=3)
    for d, sgn in zip(DIRS, (1, -1)):
        n = int(np.sum(np.sign(v) == sgn))
        need = len(_free(base, d)) + 1
        if n < need:
            raise FitError(f"{n} {d} points (v {'>' if sgn > 0 else '<'} 0); the fit of {', '.join(_free(base, d))} "
                           f"needs at least {need} in each direction")
    ev = _Evaluator(fmu, base)   # raises FmuRefused if the base is refused
    params = dict(base)
    fitted = {}
    for d, sgn in zip(DIRS, (1, -1)):
        m = np.sign(v) == sgn
        p, fd = _fit_direction(ev, params, d, v[m], F[m])
        params.update(fd)
        fitted[d] = fd
    f = ev.forces(params, v)          # the FMU's forces at the fitted parameters
    rel = (f - F) / np.abs(F)
    vmax = float(np.abs(v).max())
    grid = np.linspace(-vmax, vmax, 601)
    curve = (grid, ev.forces(params, grid))
    ev.d.close()
    return FitResult(params, v, F, f, rel, float(np.sqrt(np.mean(rel ** 2))), fitted, curve)


def report(res: FitResult) -> str:
    lines = ["fitted parameters (reliefSetting = 3, relief form reliefSplit = "
             f"{str(res.params['reliefSplit']).lower()}):"]
    for d, kv in res.fitted.items():
        lines.append(f"  {d}: " + ", ".join(f"{k} = {val:.6g}" for k, val in kv.items()))
    lines.append(f"{'v [m/s]':>10} {'F data [N]':>12} {'f FMU [N]':>12} {'error':>8}")
    for i in np.argsort(res.v):
        lines.append(f"{res.v[i]:10.4f} {res.F[i]:12.2f} {res.f[i]:12.2f} {100 * res.rel[i]:7.2f}%")
    lines.append(f"RMS relative error {100 * res.rms:.3f} % over {len(res.v)} points "
                 f"(largest {100 * np.abs(res.rel).max():.3f} %)")
    return "\n".join(lines)


def figure(res: FitResult, path: str, title: str) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5), gridspec_kw={"width_ratios": [2, 1]})
    a1.plot(res.curve[0], res.curve[1], "k-", lw=1.2, label="fit (the FMU's f at s_rel = 0)")
    a1.plot(res.v, res.F, "o", color="C3", ms=4, label="data")
    a1.set_xlabel("v [m/s] (rebound > 0)")
    a1.set_ylabel("F [N]")
    a1.legend(fontsize=8, loc="upper left")
    a1.set_title(f"RMS relative error {100 * res.rms:.2f} %", fontsize=10)
    for sgn, col in ((1, "C3"), (-1, "C0")):
        m = np.sign(res.v) == sgn
        o = np.argsort(res.v[m])
        a2.plot(res.v[m][o], 100 * res.rel[m][o], "o-", color=col, ms=3,
                label="rebound" if sgn > 0 else "compression")
    a2.legend(fontsize=8)
    a2.set_xlabel("v [m/s]")
    a2.set_ylabel("(f − F)/|F| [%]")
    a2.set_title("error at every point", fontsize=10)
    from .dyno import save_sheet
    return save_sheet(fig, [a1, a2], title, path)


# --------------------------------------------------------------------------- the SSP 1.0 parameter set
# SI base-unit exponents of the FMU's units (ssc:BaseUnit)
_UNITS = {"1": {}, "N": {"kg": 1, "m": 1, "s": -2}, "N/m": {"kg": 1, "s": -2}, "Pa": {"kg": 1, "m": -1, "s": -2},
          "kg": {"kg": 1}, "kg/m3": {"kg": 1, "m": -3}, "m": {"m": 1}, "m2": {"m": 2}, "m3": {"m": 3},
          "m/s": {"m": 1, "s": -1}, "N.s/m": {"kg": 1, "s": -1}, "N/m3": {"kg": 1, "m": -2, "s": -2}}


def write_ssv(path: str, params: dict, fmu: str, name: str, description: str):
    """Every FMU parameter of ``params`` as an SSP 1.0 .ssv (the layout of presets/*.ssv)."""
    from xml.sax.saxutils import quoteattr
    from .fmu_params import parameter_table
    table = parameter_table(fmu)
    used, body = set(), []
    for k, info in table.items():
        val = params[k]
        if info.type == "Real":
            unit = info.unit if info.unit in _UNITS else None
            u = f' unit="{unit}"' if unit else ""
            if unit:
                used.add(unit)
            body.append(f'    <ssv:Parameter name="{k}"><ssv:Real value="{float(val)!r}"{u}/></ssv:Parameter>')
        elif info.type == "Integer":
            body.append(f'    <ssv:Parameter name="{k}"><ssv:Integer value="{int(val)}"/></ssv:Parameter>')
        else:
            body.append(f'    <ssv:Parameter name="{k}"><ssv:Boolean value="{str(bool(val)).lower()}"/></ssv:Parameter>')
    units = []
    for u in sorted(used):
        attrs = "".join(f' {b}="{e}"' for b, e in _UNITS[u].items())
        units.append(f'    <ssc:Unit name="{u}"><ssc:BaseUnit{attrs}/></ssc:Unit>')
    text = "\n".join([
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"',
        '                  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"',
        f'                  version="1.0" name={quoteattr(name)} description={quoteattr(description)}>',
        "  <ssv:Parameters>", *body, "  </ssv:Parameters>",
        "  <ssv:Units>", *units, "  </ssv:Units>",
        "</ssv:ParameterSet>", ""])
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as fh:
        fh.write(text)
