"""``--preset`` per axle or corner: ``front=car_front,rear=car_rear`` or ``FL=...,FR=...,RL=...,RR=...``.

A spec with ``=`` names a preset per group (``front``/``rear``, ``F``/``R``, ``FL``/``FR``/``RL``/
``RR``, case-insensitive); each preset's parameters apply to that group's corners as if given as
``--set GROUP.NAME=VALUE`` before the command's own ``--set`` (so ``--set front.nu=1.2`` still wins).
Only the full-car commands take it; a plain name is the one preset of every corner (unchanged).
"""
from __future__ import annotations

GROUPS = {"front": "front", "rear": "rear", "f": "F", "r": "R", "fl": "FL", "fr": "FR", "rl": "RL", "rr": "RR"}
ALLOWED = "front=NAME,rear=NAME (or F=, R=) or FL=NAME,FR=NAME,RL=NAME,RR=NAME"


def is_axle_spec(text) -> bool:
    return bool(text) and "=" in text


def parse(text: str, error) -> dict:
    """{group: preset name} of a per-axle/corner spec; ``error(msg)`` raises for anything else."""
    out = {}
    for part in text.split(","):
        g, eq, name = part.partition("=")
        g, name = g.strip(), name.strip()
        if not eq or not name:
            error(f"--preset {text}: {part!r} is not GROUP=PRESET; allowed: {ALLOWED}")
        key = GROUPS.get(g.lower())
        if key is None:
            error(f"--preset {text}: unknown group {g!r}; allowed: {ALLOWED}")
        if key in out:
            error(f"--preset {text}: {g} is given twice")
        out[key] = name
    axles = {"front", "rear", "F", "R"} & set(out)
    corners = {"FL", "FR", "RL", "RR"} & set(out)
    if axles and corners:
        error(f"--preset {text}: give presets per axle or per corner, not both; allowed: {ALLOWED}")
    if {"front", "F"} <= set(out) or {"rear", "R"} <= set(out):
        error(f"--preset {text}: an axle is given twice (front and F, or rear and R)")
    return out


def items(text: str, corners: bool, error, load) -> list:
    """(key, value, unit, source) items of ``resolve`` for a per-axle/corner spec;
    ``load(name)`` gives a preset's items (name, value, unit, source)."""
    if not corners:
        error(f"--preset {text}: presets per axle or corner only apply to the full-car commands "
              "(fullcar, kpi, vehicle-figures); this command takes one preset NAME (or a path to an .ssv)")
    out = []
    for group, name in parse(text, error).items():
        for k, v, u, src in load(name):
            out.append((f"{group}.{k}", v, u, f"{src.rstrip(':')} ({group}):"))
    return out


def check_case(spec: str, args, st, fmu, error):
    """With presets per axle/corner, a given case (``mod:n=2,nu=1.0``) that sets a parameter to another
    value than a corner's preset (or ``--set GROUP.NAME``) is refused: those corners would silently
    not be the case's damper. The kind's ``relief`` counts (``conv`` = relief false)."""
    if not is_axle_spec(getattr(args, "preset", None)):
        return
    from .cli_support import Settings, parse_case
    _, own = parse_case(spec, Settings(), fmu)
    for group, kv in st.corners.items():
        for k, v in own.items():
            if k in kv and kv[k] != v:
                error(f"--case {spec} sets {k}={str(v).lower() if isinstance(v, bool) else v} but the {group} "
                      f"corners have {k}={str(kv[k]).lower() if isinstance(kv[k], bool) else kv[k]} from --preset "
                      f"{args.preset} (or --set {group}.{k}); give a case that agrees (e.g. "
                      f"{'mod' if kv.get('relief', True) else 'conv'}) or leave {k} out of it")
