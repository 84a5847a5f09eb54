"""The paper's qualitative claims, evaluated on sweep rows and bump transients (-> docs/claims.md).

:func:`compute` runs the paper's sweeps and bumps once per relief form of :data:`FORMS` (the FMU's
default split form, eq. (11) as printed, and both with the relief limit of eq. (15) taken from
the tyre stiffness, k = k_t) and :func:`side_by_side` writes them as one table with a column per
form; ``python -m quartercar claims --out docs/claims.md`` is the command.

Definitions used for "peaks" (documented in docs/rig.md):
* first peak  = maximum of the transmissibility for f <  F_SPLIT (sprung-mass band),
* second peak = maximum for f >= F_SPLIT,
  with F_SPLIT = 2.5 Hz, between the sprung-mass (1.3 Hz) and wheel-hop frequencies;
* local maxima = interior grid points larger than both neighbours (for counting peaks);
* oscillation count of a transient = number of local extrema of x(t) after the bump with
  |x| > 10 % of max|x|.
"""
from __future__ import annotations

import math

import numpy as np

F_SPLIT = 2.5


def _fy(rows, key):
    f = np.array([r["freq_hz"] for r in rows])
    y = np.array([r[key] for r in rows])
    o = np.argsort(f)
    return f[o], y[o]


def local_maxima(rows, key):
    f, y = _fy(rows, key)
    idx = [i for i in range(1, len(y) - 1) if y[i] > y[i - 1] and y[i] > y[i + 1]]
    return [(float(f[i]), float(y[i])) for i in idx]


def split_peaks(rows, key, f_split=F_SPLIT):
    f, y = _fy(rows, key)
    lo, hi = f < f_split, f >= f_split
    i1 = int(np.argmax(np.where(lo, y, -np.inf)))
    i2 = int(np.argmax(np.where(hi, y, -np.inf)))
    return (float(f[i1]), float(y[i1])), (float(f[i2]), float(y[i2]))


def oscillation_count(t, x, t_after=0.0, frac=0.1):
    t, x = np.asarray(t), np.asarray(x)
    m = t >= t_after
    x = x[m]
    thr = frac * np.max(np.abs(x))
    d = np.diff(x)
    ext = np.where((d[:-1] > 0) & (d[1:] <= 0) | (d[:-1] < 0) & (d[1:] >= 0))[0] + 1
    return int(np.sum(np.abs(x[ext]) > thr))


def low_frequency_agreement(rows_a, rows_b, key, rtol=1e-3):
    """Highest frequency up to which rows_b/rows_a - 1 stays within rtol (from the lowest one)."""
    fa, ya = _fy(rows_a, key)
    fb, yb = _fy(rows_b, key)
    if len(fa) != len(fb) or not np.allclose(fa, fb):
        raise ValueError("low_frequency_agreement needs two sweeps on the same frequencies")
    rel = np.abs(yb / ya - 1.0)
    f_ok = None
    for fi, ri in zip(fa, rel):
        if ri > rtol:
            break
        f_ok = fi
    return f_ok, float(rel[0])


def _bands(grid, sel):
    """'a-b Hz, c Hz' for the runs of consecutive grid frequencies in sel."""
    idx = [grid.index(f) for f in sel]
    runs, start = [], idx[0]
    for a, b in zip(idx, idx[1:] + [None]):
        if b != a + 1:
            runs.append((grid[start], grid[a]))
            start = b
    return ", ".join(f"{lo:.2f} Hz" if lo == hi else f"{lo:.2f}-{hi:.2f} Hz" for lo, hi in runs)


#: The quantities of a sweep row the claims use.
CLAIM_KEYS = ("T_vel_peak", "T_disp_peak", "T_vel", "T_disp")


def has_no_steady_state(row) -> bool:
    """A computed row without a steady response: not steady after t_max, or bottomed out (the
    response grew until the gas volume closed). Its amplitudes are those of its last window, which
    depend on the whole history (the last bits of the arithmetic included), so the claims take
    its transmissibilities as unbounded (+inf) and never compare its numbers."""
    return not row["steady"] and not str(row.get("status", "")).startswith("failed")


def bounded(rows):
    """The rows with the transmissibilities of every row without a steady state set to +inf."""
    return [{**r, **{k: math.inf for k in CLAIM_KEYS}} if has_no_steady_state(r) else r for r in rows]


def _v(x):
    """A transmissibility as the claims print it: 3 significant digits, or "unbounded"."""
    return "unbounded" if math.isinf(x) else f"{x:.3g}"


class FailedPoints(ValueError):
    """Raised when claims are asked for over sweep points that failed (no numbers to compare)."""


def check_rows(qc: dict, bumps: dict | None = None):
    """Refuse failed or non-finite inputs: every sweep row must have been computed (steady, or
    not steady after t_max with its last-window amplitudes) and every bump series be finite."""
    bad = []
    for name, rows in qc.items():
        for r in rows:
            vals = [r[k] for k in CLAIM_KEYS]
            if str(r.get("status", "")).startswith("failed") or not np.all(np.isfinite(vals)):
                bad.append(f"{name} at {r['freq_hz']:g} Hz: {r.get('status', '?')}")
    for name, series in (bumps or {}).items():
        if not all(np.all(np.isfinite(np.asarray(s))) for s in series):
            bad.append(f"bump {name}: non-finite response")
    if bad:
        raise FailedPoints(f"the claims refuse to be computed over {len(bad)} failed point(s): " + "; ".join(bad))


def header(freqs, overrides):
    """The first paragraph of claims.md (what produced it)."""
    return ("# The paper's claims against our model\n\nGenerated by `python -m quartercar figures` "
            f"({len(freqs)} frequencies {min(freqs):g}-{max(freqs):g} Hz; damper overrides: {overrides or 'none'}). "
            "Definitions of peaks and oscillation counts: docs/rig.md.")


def evaluate(qc: dict, bumps: dict, bump_t_after: float = 0.09):
    """qc: case name -> sweep rows; bumps: case name -> (t, x, xd, x1). Returns list of claim dicts
    (claim, paper, measured, holds, key). Raises FailedPoints if a sweep point failed."""
    check_rows(qc, bumps)
    out = []

    def add(claim, paper, measured, holds, key, uses=()):
        """uses: the relief cases' rows the claim rests on; if one has no steady state, the claim
        is marked (``unsteady``): its verdict stands, its numbers are not reproducible."""
        unsteady = sorted({r["freq_hz"] for r in uses if has_no_steady_state(r)})
        out.append({"claim": claim, "paper": paper, "measured": measured, "holds": bool(holds), "key": key,
                    "unsteady": unsteady})

    raw = {n: qc[n] for n in ("qc_mod_n2_nu0.7", "qc_mod_n2_nu1.0", "qc_mod_n2_nu1.5")}
    c2, c4 = qc["qc_conv_n2"], qc["qc_conv_n4"]
    m07, m10, m15 = (bounded(raw[n]) for n in raw)
    r07, r10, r15 = raw.values()
    grid = sorted(r["freq_hz"] for r in m10)
    for key, name in (("T_vel_peak", "velocity"), ("T_disp_peak", "displacement")):
        lm = local_maxima(c2, key)
        add(f"conventional n=2 has two transmissibility peaks ({name})", "Fig. 6",
            "local maxima " + ", ".join(f"{v:.3g} at {f:.2f} Hz" for f, v in lm), len(lm) == 2,
            f"conventional_two_peaks_{name}")
    (f1, v1), (f2, v2) = split_peaks(c2, "T_vel_peak")
    f_u = math.sqrt((160000 + 16000) / 36.0) / (2 * math.pi)
    f_wh = math.sqrt(160000 / 276.0) / (2 * math.pi)
    add("the second conventional peak is the unsprung-mass resonance", "Fig. 6 text",
        f"second peak at {f2:.2f} Hz; unsprung resonance sqrt((k_s+k_t)/m_u)/2π = {f_u:.1f} Hz; "
        f"locked suspension sqrt(k_t/(m_s+m_u))/2π = {f_wh:.2f} Hz (the n=2 orifice damping nearly "
        f"locks the suspension)", abs(f2 - f_u) < 0.2 * f_u, "second_peak_is_unsprung_resonance")
    f_ok, rel0 = low_frequency_agreement(c2, m10, "T_vel_peak")
    f_low = min(r["freq_hz"] for r in c2)
    add("modified (n=2, ν=1) equals conventional at low frequency", "Fig. 6",
        f"identical within 0.1 % from {f_low:g} Hz up to {f_ok:.2f} Hz (relief valve closed)"
        if f_ok is not None else
        f"not identical within 0.1 % even at the lowest frequency of the grid, {f_low:g} Hz "
        f"(relative difference {rel0:.2g})",
        f_ok is not None and f_ok >= 0.9, "modified_equals_conventional_at_low_frequency",
        [r for r in r10 if f_ok is None or r["freq_hz"] <= f_ok])
    (_, m1), (fm2, m2) = split_peaks(m10, "T_vel_peak")
    no_ss = [r["freq_hz"] for r in r10 if has_no_steady_state(r) and r["freq_hz"] >= F_SPLIT]
    add("modified lowers the second (high-frequency) velocity-transmissibility peak", "Fig. 6",
        f"max for f ≥ {F_SPLIT} Hz: conventional {v2:.3g} at {f2:.2f} Hz, modified {_v(m2)}"
        + (f" at {fm2:.2f} Hz" if not no_ss else "")
        + "".join(f"; modified wheel-hop peak {v:.3g} at {f:.2f} Hz" for f, v in local_maxima(m10, "T_vel_peak")
                  if f > 5.0 and not math.isinf(v))
        + (f"; no steady response (almost undamped wheel-hop resonance) at {_bands(grid, no_ss)}" if no_ss else ""),
        m2 < v2, "modified_lowers_second_peak", [r for r in r10 if r["freq_hz"] >= F_SPLIT])
    hf = [r for r in c2 if r["freq_hz"] >= 4.0]
    hm = [r for r in m10 if r["freq_hz"] >= 4.0]
    worse = [a["freq_hz"] for a, b in zip(hf, hm) if not b["T_vel_peak"] < a["T_vel_peak"]]
    add("modified is superior to conventional at higher frequencies", "Fig. 6 text",
        f"modified lower at {len(hf) - len(worse)} of {len(hf)} frequencies ≥ 4 Hz"
        + (f"; not lower at {_bands([a['freq_hz'] for a in hf], worse)}" if worse else ""),
        not worse, "modified_better_at_high_frequency", [r for r in r10 if r["freq_hz"] >= 4.0])
    (g1, w1), (g2, w2) = split_peaks(c2, "T_disp_peak")
    (h1, u1), (h2, u2) = split_peaks(c4, "T_disp_peak")
    add("n=4 lowers the second displacement-transmissibility peak", "Fig. 7",
        f"second peak n=2 {w2:.3g} at {g2:.2f} Hz, n=4 {u2:.3g} at {h2:.2f} Hz", u2 < w2,
        "n4_lowers_second_peak")
    add("n=4 raises the first displacement-transmissibility peak", "Fig. 7",
        f"first peak n=2 {w1:.3g} at {g1:.2f} Hz, n=4 {u1:.3g} at {h1:.2f} Hz", u1 > w1,
        "n4_raises_first_peak")
    (k1_, q1), _ = split_peaks(m10, "T_disp_peak")
    add("modified (n=2, ν=1) controls both peaks better than conventional n=2 and n=4", "Fig. 7 text",
        f"first peak: modified {_v(q1)} vs n=4 {u1:.3g}; second peak: modified "
        f"{_v(split_peaks(m10, 'T_disp_peak')[1][1])} vs n=2 {w2:.3g}",
        q1 < u1 and split_peaks(m10, "T_disp_peak")[1][1] < w2, "modified_controls_both_peaks", r10)
    (fa, pa), _ = split_peaks(m07, "T_vel_peak")
    (fb, pb), _ = split_peaks(m10, "T_vel_peak")
    (fc, pc), _ = split_peaks(m15, "T_vel_peak")
    low = [r for r in r07 + r10 + r15 if r["freq_hz"] < F_SPLIT]
    add("low ν (0.7) gives a (very) large resonant peak", "Fig. 8",
        f"first peak ν=0.7 {_v(pa)} at {fa:.2f} Hz, ν=1.0 {_v(pb)} at {fb:.2f} Hz, ν=1.5 {_v(pc)} at {fc:.2f} Hz"
        + "".join(f"; {nu} has no steady response at {_bands(grid, fs)}" for nu, rr in
                  (("ν=0.7", r07), ("ν=1.0", r10), ("ν=1.5", r15))
                  for fs in [[r["freq_hz"] for r in rr if has_no_steady_state(r) and r["freq_hz"] < F_SPLIT]] if fs),
        pa > pb, "low_nu_large_resonant_peak", low)
    top = max(r["freq_hz"] for r in m10)
    t07 = [r for r in m07 if r["freq_hz"] == top][0]["T_vel_peak"]
    t10 = [r for r in m10 if r["freq_hz"] == top][0]["T_vel_peak"]
    t15 = [r for r in m15 if r["freq_hz"] == top][0]["T_vel_peak"]
    add("lower ν gives lower transmissibility at high frequency", "Fig. 8",
        f"at {top:.1f} Hz: ν=0.7 {_v(t07)}, ν=1.0 {_v(t10)}, ν=1.5 {_v(t15)}", t07 < t10 < t15,
        "lower_nu_better_at_high_frequency", [r for r in r07 + r10 + r15 if r["freq_hz"] == top])
    dv = max(abs(r["T_vel_peak"] / r["T_disp_peak"] - 1) for r in c2)
    add("velocity and displacement transmissibilities differ (nonlinear system)", "Fig. 6/7 text",
        f"peak amplitudes: max |T_vel/T_disp − 1| = {dv:.1%} (conventional n=2); the fundamental "
        f"(Fourier) amplitudes are identical by definition", dv > 0.01, "velocity_vs_displacement")

    if bumps:
        t, x2, xd2, x12 = bumps["bump_conv_n2"]
        _, xm, xdm, x1m = bumps["bump_mod_n2_nu1.0"]
        _, x6, _, _ = bumps["bump_conv_n6"]
        _, xm6, _, _ = bumps["bump_mod_n6_nu1.0"]
        add("bump: modified lowers the sprung peak displacement", "Fig. 10",
            f"max x: conventional {np.max(x2):.4f} m, modified {np.max(xm):.4f} m",
            np.max(xm) < np.max(x2), "bump_modified_lowers_sprung_displacement")
        add("bump: modified lowers the sprung peak velocity", "Fig. 11",
            f"max |dx/dt|: conventional {np.max(np.abs(xd2)):.3f} m/s, modified {np.max(np.abs(xdm)):.3f} m/s",
            np.max(np.abs(xdm)) < np.max(np.abs(xd2)), "bump_modified_lowers_sprung_velocity")
        o2, om = oscillation_count(t, x2, bump_t_after), oscillation_count(t, xm, bump_t_after)
        add("bump: modified sprung response is less oscillatory", "Fig. 10/11 text",
            f"extrema > 10 % of max in 0.09-3 s: conventional {o2}, modified {om}", om < o2,
            "bump_sprung_less_oscillatory")
        r1 = np.max(x1m) / np.max(x12) - 1
        add("bump: modified unsprung peak only slightly larger than conventional", "Fig. 12",
            f"max x1: conventional {np.max(x12):.4f} m, modified {np.max(x1m):.4f} m ({r1:+.0%})",
            0 < r1 < 0.2, "bump_unsprung_slightly_larger")
        u2, um = oscillation_count(t, x12, bump_t_after), oscillation_count(t, x1m, bump_t_after)
        add("bump: modified unsprung response has fewer oscillations", "Fig. 12 text",
            f"extrema > 10 % of max in 0.09-3 s: conventional {u2}, modified {um}", um < u2,
            "bump_unsprung_fewer_oscillations")
        o6 = oscillation_count(t, x6, bump_t_after)
        add("bump n=6: conventional peak slightly lower than n=2, fewer oscillations", "Fig. 13 text",
            f"max x: n=2 {np.max(x2):.4f} m, n=6 {np.max(x6):.4f} m; extrema n=2 {o2}, n=6 {o6}",
            np.max(x6) < np.max(x2) and o6 < o2, "bump_n6_conventional_better_than_n2")
        om6 = oscillation_count(t, xm6, bump_t_after)
        add("bump n=6: modified better than conventional in peak and oscillations", "Fig. 13 text",
            f"max x: conventional {np.max(x6):.4f} m, modified {np.max(xm6):.4f} m; extrema {o6} vs {om6}",
            np.max(xm6) < np.max(x6) and om6 < o6, "bump_n6_modified_better_than_conventional")
    return out


#: docs/claims.md: the CLI writes everything above this heading, and keeps what follows it.
NOTES_MARK = "## Notes"

#: The relief forms compared in docs/claims.md: (column id, column title, damper overrides). The
#: first is the FMU's default (docs/model.md D7: the relief valves bypass the piston only); the
#: k = k_t columns are the other reading of eq. (15) (docs/model.md D6), for both forms.
FORMS = (
    ("split", "split relief (default)", {}),
    ("eq11", "eq. (11) as printed", {"reliefSplit": False}),
    ("split_kt", "split, k = k_t", {"k": "k_t"}),
    ("eq11_kt", "eq. (11), k = k_t", {"reliefSplit": False, "k": "k_t"}),
)
#: Cases without relief valves: reliefSplit and the relief limit's k (eqs. 11, 15) do not enter
#: their force, so they are computed once and shared by every column.
SHARED_CASES = ("qc_conv_n2", "qc_conv_n4", "bump_conv_n2", "bump_conv_n6")


def compute(fmu, freqs, n_workers=2, scheduler=None, progress=False, options=None, vehicle=(),
            overrides=None, bump_road=None, bump_time=3.0, forms=FORMS, report=True, rows=None):
    """Sweeps and bumps of the paper's cases for every relief form -> (rows, bumps, {form id: claims}).

    rows: every sweep row (the relief cases' names prefixed with "<form id>:"); bumps: {name:
    (t, x, xd, x1)}, likewise. Raises FailedPoints if a sweep point failed. Given ``rows`` (of an
    earlier run, e.g. read back from its CSV) the sweeps are not run again; they must cover every
    case at every frequency."""
    from .bump import transient
    from .figures import bump_cases, quartercar_cases
    from .model import Bump, QuarterCar
    from .sweep import Case, _damper, by_case, sweep
    base = dict(overrides or {})
    k_t = QuarterCar(**dict(vehicle)).k_t
    forms = [(f, t, {k: (k_t if v == "k_t" else v) for k, v in ov.items()}) for f, t, ov in forms]
    cases = [c for c in quartercar_cases(base, vehicle=vehicle) if c.name in SHARED_CASES]
    bcases = [c for c in bump_cases(base) if c.name in SHARED_CASES]
    for fid, _, ov in forms:
        o = {**base, **ov}
        cases += [Case(f"{fid}:{c.name}", c.damper, c.model, c.vehicle, c.label)
                  for c in quartercar_cases(o, vehicle=vehicle) if c.name not in SHARED_CASES]
        bcases += [Case(f"{fid}:{c.name}", c.damper, label=c.label) for c in bump_cases(o) if c.name not in SHARED_CASES]
    if rows is None:
        rows = sweep(cases, freqs, fmu, n_workers=n_workers, scheduler=scheduler, progress=progress,
                     options=options, desc="claims sweeps", report=report)
    else:
        have = {(r["case"], round(float(r["freq_hz"]), 6)) for r in rows}
        missing = [(c.name, f) for c in cases for f in freqs if (c.name, round(float(f), 6)) not in have]
        if missing or len(rows) != len(cases) * len(freqs):
            raise ValueError(f"the given sweep rows do not match the claims' cases and frequencies "
                             f"({len(rows)} rows for {len(cases)} cases x {len(freqs)} frequencies; "
                             f"missing e.g. {missing[:3]})")
    road = bump_road or Bump()
    bumps = {}
    for c in bcases:
        r = transient(_damper(fmu, c.damper), road=road, model=QuarterCar(**dict(vehicle)), t_end=bump_time)
        bumps[c.name] = (r.t, r.y[:, 0], r.y[:, 1], r.y[:, 2])
    qc = by_case(rows)
    return rows, bumps, {fid: evaluate(form_view(qc, fid), form_view(bumps, fid)) for fid, _, _ in forms}


def form_view(d: dict, fid: str) -> dict:
    """The cases of one column of :func:`compute`'s output ({name: ...}) under their own names:
    the shared conventional cases and the form's relief cases without their "<form id>:" prefix."""
    return {n.split(":", 1)[-1]: v for n, v in d.items() if ":" not in n or n.startswith(fid + ":")}


def side_by_side_header(freqs, overrides, vehicle=(), forms=FORMS):
    """The first paragraph of docs/claims.md: what produced it, what each column is."""
    def setting(ov):
        return ", ".join(f"{k}={v}" for k, v in ov.items()) or "the FMU's defaults"
    cols = "; ".join(f"{t}: {setting(ov)}" for _, t, ov in forms)
    return ("# The paper's claims against our model\n\nGenerated by `python -m quartercar claims --out docs/claims.md` "
            f"({len(freqs)} frequencies {min(freqs):g}-{max(freqs):g} Hz; damper overrides for every column: "
            f"{overrides or 'none'}; vehicle overrides: {dict(vehicle) or 'none'}). Columns: {cols} "
            "(k_t: the vehicle's tyre stiffness). The conventional dampers (no relief valves) are the same "
            "in every column. Definitions of peaks and oscillation counts: docs/rig.md.")


#: The mark of a claim that rests on points without a steady response (see :func:`evaluate`).
UNSTEADY_MARK = "†"
UNSTEADY_NOTE = (f"{UNSTEADY_MARK}: the claim rests on points without a steady response (not steady after "
                 "t_max, or bottomed out: the gas volume closed), taken as unbounded; their numbers are the "
                 "last window's, which depend on the last bits of the arithmetic and differ between machines, "
                 "the verdict does not (docs/rig.md).")


def verdict(c):
    """A claim's cell: yes / **no**, marked when it rests on points without a steady response."""
    return ("yes" if c["holds"] else "**no**") + (UNSTEADY_MARK if c.get("unsteady") else "")


def side_by_side(results, header="", forms=FORMS):
    """One table, a column per relief form (holds yes/no), the default form's numbers, the counts;
    then the numbers of every form."""
    ids = [f for f, _, _ in forms]
    titles = {f: t for f, t, _ in forms}
    first = results[ids[0]]
    lines = [header, "", "| # | claim (paper) | where | our number (" + titles[ids[0]] + ") | "
             + " | ".join(titles[f] for f in ids) + " |", "|---|---|---|---|" + "---|" * len(ids)]
    for i, c in enumerate(first, 1):
        lines.append(f"| {i} | {c['claim']} | {c['paper']} | {c['measured']} | "
                     + " | ".join(verdict(results[f][i - 1]) for f in ids) + " |")
    lines.append("| | **claims that hold** | | | " + " | ".join(
        f"**{sum(c['holds'] for c in results[f])} of {len(results[f])}**" for f in ids) + " |")
    if any(c.get("unsteady") for f in ids for c in results[f]):
        lines += ["", UNSTEADY_NOTE]
    for f in ids[1:]:
        lines += ["", f"## {titles[f]}: our numbers", "", "| # | our number | holds |", "|---|---|---|"]
        lines += [f"| {i} | {c['measured']} | {verdict(c)} |" for i, c in enumerate(results[f], 1)]
    return "\n".join(lines) + "\n"


def counts(results, forms=FORMS):
    """{form id: number of claims that hold}."""
    return {f: sum(c["holds"] for c in results[f]) for f, _, _ in forms}


def markdown(claims, header=""):
    lines = [header, "", "| # | claim (paper) | where | our number | holds |", "|---|---|---|---|---|"]
    for i, c in enumerate(claims, 1):
        lines.append(f"| {i} | {c['claim']} | {c['paper']} | {c['measured']} | {verdict(c)} |")
    if any(c.get("unsteady") for c in claims):
        lines += ["", UNSTEADY_NOTE]
    return "\n".join(lines) + "\n"
