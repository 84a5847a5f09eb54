"""What made a result file, and the units of its columns, written into the CSV itself.

Format (pandas: ``pd.read_csv(path, comment="#")``; Excel shows the lines as they are)::

    # quartercar kpi                                   <- the command
    # rig: quartercar 0.1.0, git 1a2b3c4 (modified)     <- "key: value" provenance lines
    # fmu: target/fmu/HydraulicDamper.fmu, guid {...}, version 0.3.0, FMI 2.0
    # ...
    case,label,a_wz,...                               <- the header
    #[-],[-],[m/s^2],...                              <- the units row ("#" then the first unit)
    ...                                               <- the data

Every line before the header starts with ``#``, and so does the units row right after it, so a
comment-aware reader skips them; :func:`read_rows` (and :func:`data_lines` for other readers) does
so for the rig's own readers. Dimensionless columns have ``[-]``, text columns ``[]``.
"""
from __future__ import annotations

import csv
import os
import subprocess

from . import __version__

_CORNERS = ("FL", "FR", "RL", "RR", "F", "R")

#: units of KPI row columns (besides kpi.UNITS); per-corner KPIs by their base name
_ROW_UNITS = {"t_start": "s", "t_end": "s", "speed": "m/s", "wall_s": "s", "psd_df": "Hz", "n": "-", "nu": "-",
              "n_steps": "-", "n_rejected": "-", "n_seeds": "-", "reliefSetting": "-",
              "tyre_load_rms": "N", "tyre_load_rms_rel": "-", "lift_off_frac": "-", "travel_rms": "m",
              "travel_peak": "m", "damper_energy": "J"}
#: units of time-series columns (fullcar --out, vehicle_pothole.csv) by their last part
_SERIES_UNITS = {"t": "s", "z": "m", "theta": "rad", "phi": "rad", "z_dot": "m/s", "theta_dot": "rad/s",
                 "phi_dot": "rad/s", "a_z_cg": "m/s^2", "a_theta": "rad/s^2", "a_phi": "rad/s^2",
                 "a_z_seat": "m/s^2", "z_r": "m", "s_rel": "m", "v_rel": "m/s", "f": "N", "f_damp": "N",
                 "valve": "-", "F_tyre": "N", "F_tyre_dyn": "N", "s": "m", "z_left": "m", "z_right": "m"}
#: units of the quarter-car commands' columns (sweep rows, bump series and peaks, dyno; docs/rig.md)
_QUARTERCAR_UNITS = {
    # sweep rows: the case's damper parameters and the steady-state results
    "case": "", "label": "", "model": "", "relief": "", "k": "N/m", "X_i": "m", "freq_hz": "Hz", "steady": "",
    "T_disp": "-", "T_disp_peak": "-", "T_vel": "-", "T_vel_peak": "-", "Tu_disp": "-", "Tu_disp_peak": "-",
    "z_amp": "m", "vrel_amp": "m/s", "p12_amp": "Pa", "fdamp_amp": "N", "beta_peak": "-", "beta_eq": "-",
    "valve_open_frac": "-", "residual": "-", "amp_change": "-", "n_extrapolations": "-",
    "n_extrapolations_rejected": "-", "window_periods": "-", "n_evals": "-", "status": "",
    # bump series (<case>:x ...) and peaks
    "x_i": "m", "x": "m", "xd": "m/s", "x1": "m", "x1d": "m/s", "xdd": "m/s^2", "x1dd": "m/s^2",
    "x_max": "m", "x_min": "m", "xd_absmax": "m/s", "x1_max": "m", "x1_min": "m", "t_x_max": "s",
    # dyno characteristic and loops
    "v_peak": "m/s", "freq": "Hz", "f_rebound": "N", "f_compression": "N", "f_max": "N", "f_min": "N",
    "work": "J", "energy": "J"}


def unit(column: str) -> str:
    """The unit of a column the rig's commands write ('' for text columns, and for a column it does
    not know: a writer passes those, e.g. force_velocity.csv's per-damper columns)."""
    from .kpi import UNITS
    last = column.rsplit(":", 1)[-1]
    if last in _SERIES_UNITS:
        return _SERIES_UNITS[last]
    if last in _QUARTERCAR_UNITS:
        return _QUARTERCAR_UNITS[last]
    if last.startswith("z_u"):
        return "m/s" if last.endswith("_dot") else "m"
    base = last[:-4] if last.endswith("_std") else last
    for table in (UNITS, _ROW_UNITS):
        if base in table:
            return table[base]
    head, _, corner = base.rpartition("_")
    if corner in _CORNERS and head in _ROW_UNITS:
        return _ROW_UNITS[head]
    return ""


def git_commit(path: str | None = None) -> str:
    """The rig's git commit ('1a2b3c4', '(modified)' if the work tree differs), or 'unknown'."""
    here = path or os.path.dirname(os.path.abspath(__file__))
    try:
        rev = subprocess.run(["git", "-C", here, "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True,
                             timeout=5)
        if rev.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5)
        return rev.stdout.strip() + (" (modified)" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def fmu_line(path: str) -> str:
    """'PATH, guid {...}, model HydraulicDamper, version X, FMI 2.0' from the FMU's modelDescription.xml."""
    if path == "python":
        return "python (the rig's stand-in, no FMU)"
    from fmpy import read_model_description
    md = read_model_description(path)
    guid = getattr(md, "guid", None) or getattr(md, "instantiationToken", None)
    return (f"{path}, guid {guid}, model {md.modelName}, version {md.version or 'not given'}, "
            f"FMI {md.fmiVersion}, generated by {md.generationTool or 'not given'}")


def settings_lines(args, st=None) -> list:
    """The preset and every --set of a command's arguments, as given (in order)."""
    sets = list(getattr(args, "set", None) or [])
    return [("preset", getattr(args, "preset", None) or "none"), ("set", "; ".join(sets) if sets else "none")]


def header(command: str, items: list) -> list:
    """The comment lines: the command, the rig and its git commit, then ``items`` [(key, value)]."""
    return [f"quartercar {command}", f"rig: quartercar {__version__}, git {git_commit()}"] + \
        [f"{k}: {v}" for k, v in items]


def write_rows(path: str, rows: list, meta: list, keys: list | None = None, units: dict | None = None):
    """Rows (dicts) into a CSV with the comment lines ``meta`` and a units row (``units`` {column:
    unit} before :func:`unit`); keys starting with '_' are not written; floats with 10 significant
    digits."""
    if keys is None:
        keys = []
        for r in rows:
            keys += [k for k in r if k not in keys and not k.startswith("_")]
    return _write(path, meta, keys, units, ([_fmt(r.get(k, "")) for k in keys] for r in rows))


def write_columns(path: str, columns: dict, meta: list, units: dict | None = None):
    """Equal-length columns {name: array} into a CSV with comment lines and a units row (``units``
    {column: unit} before :func:`unit`)."""
    keys = list(columns)
    n = len(columns[keys[0]])
    return _write(path, meta, keys, units, ([f"{columns[k][i]:.10g}" for k in keys] for i in range(n)))


def _write(path: str, meta: list, keys: list, units: dict | None, rows) -> str:
    """The file both writers make: the comment lines ``meta``, the header, the units row, then
    ``rows`` (lists of cells, already formatted)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)) or ".", exist_ok=True)
    with open(path, "w", newline="") as fh:
        for line in meta:
            fh.write(f"# {line}\n")
        w = csv.writer(fh)
        w.writerow(keys)
        w.writerow(units_row(keys, units))
        w.writerows(rows)
    return path


def units_row(keys, units: dict | None = None) -> list:
    given = units or {}
    cells = [f"[{given[k] if k in given else unit(k)}]" for k in keys]
    cells[0] = "#" + cells[0]
    return cells


def _fmt(v):
    return f"{v:.10g}" if isinstance(v, float) else v


def data_lines(fh):
    """The lines of an open CSV without its comment lines and units row (those starting with '#')."""
    return (line for line in fh if not line.startswith("#"))


def read_meta(path: str) -> dict:
    """{key: value} of the comment lines before the header ('command' for the first)."""
    out = {}
    with open(path, newline="") as fh:
        for i, line in enumerate(fh):
            if not line.startswith("#"):
                break
            text = line[1:].strip()
            key, sep, val = text.partition(": ")
            if i == 0 and not sep:
                out["command"] = text
            elif sep:
                out[key] = val
    return out


def read_units(path: str) -> dict:
    """{column: unit} from the units row."""
    with open(path, newline="") as fh:
        lines = [line for line in fh]
    i = next(j for j, line in enumerate(lines) if not line.startswith("#"))
    keys = next(csv.reader([lines[i]]))
    cells = next(csv.reader([lines[i + 1]]))
    cells[0] = cells[0].lstrip("#")
    return {k: c.strip("[]") for k, c in zip(keys, cells)}


def read_rows(path: str) -> list:
    """The rows of a CSV as dicts of strings, comment lines and the units row skipped."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(data_lines(fh)))
