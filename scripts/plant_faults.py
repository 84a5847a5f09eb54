#!/usr/bin/env python3
"""Plant realistic single faults outside the Rust core, one at a time, and see which test catches each.

Each fault is one textual replacement in one file of the rig (rig/quartercar), the KPIs, the roads,
the vehicle FMUs (vehicle-fmu/src, fullcar-fmu/src, rebuilt), the SSP packages (ssp/, scripts/ssp_tools.py, rebuilt)
or the presets (presets/, the package rebuilt). For every fault the script

1. lays out a scratch copy of the repository at a fixed commit (``git archive``; default HEAD) in
   ``--work`` (default /tmp/plant_faults/repo), with ``.venv`` linked to this checkout's and
   ``target`` to a build directory kept across faults (seeded once from this checkout's
   target/release, so that only the workspace's own crates are compiled there);
2. with ``--tests-rev REV`` replaces tests/python by that revision's (the "before" run);
3. applies the fault (the text must occur exactly once), rebuilds the FMUs and the SSP package
   (``cargo run -p build-fmu --release``) when the fault is in vehicle-fmu/, fullcar-fmu/, ssp/ or presets/;
4. runs the fault's test files with pytest ``-x`` and records the first failing test;
5. puts the file back (and rebuilds again after a Rust or package fault).

A control run without a fault comes first: a test that fails there is deselected for every fault
(listed in the output). Slow tests that no fault here concerns (the paper's claims, the Dask
clusters, the pip-installed rig, the printed form's wheel-hop points) are deselected throughout
(``DESELECT``). The result is a markdown table (fault -> first failing test, or NOT caught) and
a count. Not part of CI (about 1-2 h for both runs on 2 cores). docs/faults.md has the table of
the last run.

    .venv/bin/python scripts/plant_faults.py                      # with the tests of HEAD
    .venv/bin/python scripts/plant_faults.py --tests-rev 8a538c6  # with the tests of 8a538c6
    .venv/bin/python scripts/plant_faults.py --only kpi_default_window --keep
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]

T = "tests/python/"
VEHICLE = [T + "test_vehicle.py", T + "test_vehicle_cli.py", T + "test_independent_kpis.py"]
VEHICLE_FMU = [T + "test_vehicle_fmu.py", T + "test_ssp.py", T + "test_libcosim.py",
               T + "test_independent_vehicle_fmu.py", T + "test_independent_ssp.py"]
SSP = [T + "test_ssp.py", T + "test_vehicle_fmu.py", T + "test_libcosim.py", T + "test_independent_ssp.py"]
PRESETS = [T + "test_presets.py", T + "test_vehicle_cli.py", T + "test_ssp.py", T + "test_independent_presets.py",
           T + "test_independent_damper_outputs.py", T + "test_independent_ssp.py"]
RIG = [T + "test_rig_quartercar.py", T + "test_rig_me.py", T + "test_rig_implicit.py", T + "test_rig_fmi3.py",
       T + "test_vehicle.py", T + "test_vehicle_cli.py", T + "test_ssp.py", T + "test_independent_rig_params.py",
       T + "test_independent_kpis.py", T + "test_independent_ssp.py"]
FULLCAR_SSP = [T + "test_ssp_fullcar.py"]
FULLCAR_FMU = [T + "test_fullcar_body_fmu.py", T + "test_ssp_fullcar.py"]
SEMIACTIVE = [T + "test_semiactive.py"]
STUDIES = [T + "test_vehicle_studies.py"]
DESELECT = "not claim and not paper_sweeps and not wheel_hop_points and not dask and not installed_rig"

# name, what (one line), file, old text, new text, test files
FAULTS = [
    # ---- the eight kinds of issue 19
    ("roads_class_table", "ISO 8608 class table typed out, one value wrong (G 63536e-6, not 65536e-6)",
     "rig/quartercar/roads.py", 'ISO_CLASSES = {c: 16e-6 * 4.0 ** i for i, c in enumerate("ABCDEFGH")}',
     'ISO_CLASSES = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6, "F": 16384e-6, '
     '"G": 63536e-6, "H": 262144e-6}', VEHICLE),
    ("kpi_corner_static_load", "per-corner tyre-load KPI divided by the front-left corner's static load",
     "rig/quartercar/kpi.py", "r = f_rms / result.f_static[j]", "r = f_rms / result.f_static[0]",
     VEHICLE),
    ("kpi_default_window", "KPIs' default window starts 0.5 s (not 1 s) after the rear axle passed the fade-in",
     "rig/quartercar/kpi.py", "(car.wheelbase + 5.0) / result.speed + 1.0", "(car.wheelbase + 5.0) / result.speed + 0.5",
     VEHICLE),
    ("seat_acc_pitch_sign", "seat acceleration from the wrong body motion: pitch term with the wrong sign",
     "rig/quartercar/vehicle_master.py", "a = self.acc[:, 0] - x * self.acc[:, 1]",
     "a = self.acc[:, 0] + x * self.acc[:, 1]", VEHICLE),
    ("vfmu_static_tyre_load", "vehicle FMU: static tyre load F_static = m_s g (wheel mass left out)",
     "vehicle-fmu/src/model.rs", "(self.m_s + self.m_u) * self.g", "self.m_s * self.g", VEHICLE_FMU),
    ("ssd_damper_binding", "the .ssd binds the damper to paper_modified_nu1.5.ssv (documented: nu1.0)",
     "ssp/QuarterCar.ssd", 'source="resources/paper_modified_nu1.0.ssv"', 'source="resources/paper_modified_nu1.5.ssv"',
     SSP),
    ("preset_p_relief_20pct", "car_front: p_relief_rebound 20 % high (documented 9.231e5 Pa)", "presets/car_front.ssv",
     'name="p_relief_rebound"><ssv:Real value="923100.0"', 'name="p_relief_rebound"><ssv:Real value="1107720.0"',
     PRESETS),
    ("alike_damper_record", "the damper record shared by the rig and its reference: X_i 1.68e-3 (digits swapped)",
     "rig/quartercar/damper_ref.py", "X_i: float = 1.86e-3", "X_i: float = 1.68e-3", RIG),
    # ---- more of the same families
    ("alike_damper_gas_volume", "the damper record shared by the rig and its reference: V0 1.6e-4 (documented 1.9e-4)",
     "rig/quartercar/damper_ref.py", "V0: float = 1.9e-4", "V0: float = 1.6e-4", RIG),
    ("alike_car_inertia", "the car record shared by the rig and its reference: I_y 2250 (digits swapped)",
     "rig/quartercar/vehicle.py", "I_y: float = 2520.0", "I_y: float = 2250.0", VEHICLE),
    ("alike_road_frequencies", "the road samples shared by the rig and its reference: n_i = n_min + i dn",
     "rig/quartercar/roads.py", "n = n_min + (np.arange(m) + 0.5) * dn", "n = n_min + np.arange(m) * dn", VEHICLE),
    ("kpi_travel_peak_max", "travel_peak_max takes the RMS travels", "rig/quartercar/kpi.py",
     'out["travel_peak_max"] = max(tpk)', 'out["travel_peak_max"] = max(trms)', VEHICLE),
    ("vehicle_static_load", "static tyre load without the wheel's weight", "rig/quartercar/vehicle.py",
     "return np.array([(c.m_c + c.m_u) * G for c in self.corners])", "return np.array([c.m_c * G for c in self.corners])",
     VEHICLE),
    ("study_corner_mass", "eq. (15)'s m per corner includes the wheel", "rig/quartercar/vehicle_study.py",
     'kw = {"k": c.k_s, "m": c.m_c}', 'kw = {"k": c.k_s, "m": c.m_c + c.m_u}', VEHICLE),
    ("study_axle_groups", "front/rear override groups swapped", "rig/quartercar/vehicle_study.py",
     'keys = ["front" if axle == "F" else "rear", axle]', 'keys = ["rear" if axle == "F" else "front", axle]', VEHICLE),
    ("tradeoff_nu", "the trade-off chart's nu = 1.2 instead of 1.5", "rig/quartercar/vehicle_study.py",
     "for nu in (0.7, 1.0, 1.5):", "for nu in (0.7, 1.0, 1.2):", VEHICLE),
    ("roads_fade_default", "ISO road fade-in over 2 m (documented 5 m)", "rig/quartercar/roads.py",
     "n_min: float = 0.011, n_max: float = 2.83, w: float = W, fade: float = 5.0,",
     "n_min: float = 0.011, n_max: float = 2.83, w: float = W, fade: float = 2.0,", VEHICLE),
    ("roads_lr_sign", "correlated right track: phi + arccos(rho) without the random sign", "rig/quartercar/roads.py",
     "phi_r = phi_l + signs * math.acos(rho)", "phi_r = phi_l + math.acos(rho)", VEHICLE),
    ("vfmu_h_sub", "vehicle FMU: h_sub from (k_s + k_t)/m_u (Gershgorin bound wrong)", "vehicle-fmu/src/model.rs",
     "(2.0 * self.k_s + self.k_t) / self.m_u", "(self.k_s + self.k_t) / self.m_u", VEHICLE_FMU),
    ("vfmu_partial_au", "vehicle FMU: d a_u / d x_i with the wrong sign", "vehicle-fmu/src/model.rs",
     "1.0 / mu, kt / mu)", "1.0 / mu, -kt / mu)", VEHICLE_FMU),
    ("vfmu_param_slot", "vehicle FMU: parameter g stored in bump_h's slot", "vehicle-fmu/src/model.rs",
     "x if x == Vr::G as u32 => &mut p.g,", "x if x == Vr::G as u32 => &mut p.bump_h,", VEHICLE_FMU),
    ("bump_set_u0", "quarter_car_bump.ssv: bump_u0 -0.2254 (documented -0.2524)", "ssp/quarter_car_bump.ssv",
     'value="-0.2524"', 'value="-0.2254"', SSP),
    ("preset_mass_20pct", "paper_modified_nu1.5: m 20 % high (documented 240 kg)", "presets/paper_modified_nu1.5.ssv",
     'name="m"><ssv:Real value="240.0"', 'name="m"><ssv:Real value="288.0"', PRESETS),
    ("preset_gas_volume_20pct", "car_front_symmetric: V0 20 % high (documented 120 cm^3)", "presets/car_front_symmetric.ssv",
     'name="V0"><ssv:Real value="0.00012"', 'name="V0"><ssv:Real value="0.000144"', PRESETS),
    ("ssp_tools_booleans", "ssp_tools: the bindings' Booleans read as false", "scripts/ssp_tools.py",
     'lambda s: s.strip().lower() == "true"', 'lambda s: s.strip().lower() == "1"', SSP),
    # ---- the additions of issue 21: the full car as an SSP package, semi-active control, seed averaging
    ("fullcar_ssd_swapped_forces", "FullCar.ssd: the front dampers' forces bound to each other's corner",
     "ssp/FullCar.ssd",
     '<ssd:Connection startElement="damper_FL" startConnector="f" endElement="body" endConnector="f_FL"/>\n'
     '      <ssd:Connection startElement="body" startConnector="s_rel_FR" endElement="damper_FR" endConnector="s_rel"/>\n'
     '      <ssd:Connection startElement="body" startConnector="v_rel_FR" endElement="damper_FR" endConnector="v_rel"/>\n'
     '      <ssd:Connection startElement="damper_FR" startConnector="f" endElement="body" endConnector="f_FR"/>',
     '<ssd:Connection startElement="damper_FL" startConnector="f" endElement="body" endConnector="f_FR"/>\n'
     '      <ssd:Connection startElement="body" startConnector="s_rel_FR" endElement="damper_FR" endConnector="s_rel"/>\n'
     '      <ssd:Connection startElement="body" startConnector="v_rel_FR" endElement="damper_FR" endConnector="v_rel"/>\n'
     '      <ssd:Connection startElement="damper_FR" startConnector="f" endElement="body" endConnector="f_FL"/>',
     FULLCAR_SSP),
    ("fullcar_bump_mass_20pct", "full_car_bump.ssv: m_s 20 % high (documented 1400 kg)", "ssp/full_car_bump.ssv",
     '<ssv:Parameter name="m_s"><ssv:Real value="1400.0"', '<ssv:Parameter name="m_s"><ssv:Real value="1680.0"',
     FULLCAR_SSP),
    ("fullcar_fmu_roll_travel", "FullCarBody: each corner's v_rel with the roll term's sign wrong",
     "fullcar-fmu/src/model.rs", "v[j] = y[NQ] - c.x[j] * y[NQ + 1] + c.y[j] * y[NQ + 2] - y[NQ + 3 + j];",
     "v[j] = y[NQ] - c.x[j] * y[NQ + 1] - c.y[j] * y[NQ + 2] - y[NQ + 3 + j];", FULLCAR_FMU),
    ("skyhook_roll_sign", "semi-active: the body velocity at a corner with the roll term's sign wrong",
     "rig/quartercar/vehicle_master.py", "vb = [zd - eq.x[j] * thd + eq.y[j] * phd for j in range(eq.nc)]",
     "vb = [zd - eq.x[j] * thd - eq.y[j] * phd for j in range(eq.nc)]", SEMIACTIVE),
    ("seed_std_ddof0", "seed averaging: the KPIs' standard deviation with ddof = 0 (documented ddof = 1)",
     "rig/quartercar/vehicle_study.py", "float(np.std(x, ddof=1))", "float(np.std(x))", STUDIES),
]
REBUILD = ("vehicle-fmu/", "fullcar-fmu/", "ssp/", "presets/")


def sh(cmd, cwd, timeout=None, env=None):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


class Scratch:
    def __init__(self, work: pathlib.Path, commit: str | None, tests_rev: str | None):
        self.work, self.commit, self.tests_rev = work, commit, tests_rev  # commit None: the work tree
        self.repo = work / "repo"
        self.target = work / "target"
        self.env = {k: v for k, v in os.environ.items() if k not in ("HYDRAULIC_DAMPER_FMU", "PYTHONPATH",
                                                                     "CARGO_TARGET_DIR", "HYDRAULIC_DAMPER_PRESETS")}

    def snapshot_worktree(self):
        """The checkout's tracked files as they are now (uncommitted changes included), mtimes
        kept, copied once into work/pristine: every fault starts from the same snapshot."""
        self.pristine = self.work / "pristine"
        if self.pristine.exists():
            shutil.rmtree(self.pristine)
        files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
        for rel in files.decode().split("\0"):
            src = ROOT / rel
            if rel and src.is_file() and not src.is_symlink():
                dst = self.pristine / rel
                dst.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, dst)

    def _archive(self, rev, dest, paths=()):
        tar = subprocess.run(["git", "archive", "--format=tar", rev, *paths], cwd=ROOT, capture_output=True,
                             check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(dest)], input=tar, check=True)

    def lay_out(self):
        """A fresh copy of the commit (and the tests of tests_rev)."""
        if self.repo.exists():
            shutil.rmtree(self.repo)
        self.repo.mkdir(parents=True)
        if self.commit:
            self._archive(self.commit, self.repo)
        else:
            shutil.copytree(self.pristine, self.repo, dirs_exist_ok=True, copy_function=shutil.copy2)
        if self.tests_rev:
            shutil.rmtree(self.repo / "tests" / "python")
            self._archive(self.tests_rev, self.repo, ["tests/python"])
        (self.repo / ".venv").symlink_to(ROOT / ".venv")
        (self.repo / "target").symlink_to(self.target)

    def seed_target(self):
        if not (self.target / "release").exists():
            self.target.mkdir(parents=True, exist_ok=True)
            print(f"seeding {self.target}/release from {ROOT}/target/release", flush=True)
            subprocess.run(["cp", "-a", str(ROOT / "target" / "release"), str(self.target / "release")], check=True)

    def build(self):
        t0 = time.time()
        r = sh(["cargo", "run", "-q", "-p", "build-fmu", "--release"], self.repo, timeout=3600, env=self.env)
        if r.returncode != 0:
            raise RuntimeError(f"build failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
        return time.time() - t0

    def pytest(self, files, deselect=(), timeout=2400):
        files = [f for f in files if (self.repo / f).is_file()]
        if not files:
            return None, "no test file", 0.0
        cmd = [str(self.repo / ".venv" / "bin" / "python"), "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
               "-rfE", "-k", DESELECT, *files]
        for d in deselect:
            cmd += ["--deselect", d]
        t0 = time.time()
        try:
            r = sh(cmd, self.repo, timeout=timeout, env=self.env)
        except subprocess.TimeoutExpired:
            return None, f"timeout after {timeout} s", time.time() - t0
        out = r.stdout + r.stderr
        failed = re.findall(r"^(?:FAILED|ERROR) (\S+)", out, re.M)
        tail = out.strip().splitlines()[-1] if out.strip() else ""
        if r.returncode == 0:
            return [], tail, time.time() - t0
        return failed or [f"pytest rc {r.returncode}"], tail, time.time() - t0


def apply(repo: pathlib.Path, path: str, old: str, new: str):
    p = repo / path
    text = p.read_text()
    n = text.count(old)
    if n != 1:
        raise RuntimeError(f"{path}: the fault's text occurs {n} times (must be once): {old!r}")
    p.write_text(text.replace(old, new))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--commit", default="HEAD", help="the code under test (default HEAD)")
    ap.add_argument("--worktree", action="store_true",
                    help="test the checkout's tracked files as they are now (uncommitted changes included)")
    ap.add_argument("--reuse-snapshot", action="store_true",
                    help="with --worktree: reuse the snapshot of the previous run (work/pristine), e.g. for the "
                         "'before' run of the same code")
    ap.add_argument("--tests-rev", default=None, help="take tests/python from this revision (the 'before' run)")
    ap.add_argument("--work", default="/tmp/plant_faults", help="scratch directory (kept across runs)")
    ap.add_argument("--only", default=None, help="comma-separated fault names")
    ap.add_argument("--list", action="store_true", help="list the faults and exit")
    ap.add_argument("--no-control", action="store_true", help="skip the control run")
    ap.add_argument("--json", default=None, help="also write the results as JSON here")
    ap.add_argument("--keep", action="store_true", help="leave the last scratch copy in place")
    args = ap.parse_args(argv)
    faults = FAULTS
    if args.only:
        want = set(args.only.split(","))
        unknown = want - {f[0] for f in FAULTS}
        if unknown:
            ap.error(f"--only: unknown fault(s) {', '.join(sorted(unknown))}; known: {', '.join(f[0] for f in FAULTS)}")
        faults = [f for f in FAULTS if f[0] in want]
    if args.list:
        for name, what, path, *_ in faults:
            print(f"{name:26s} {path:36s} {what}")
        return 0
    commit = subprocess.run(["git", "rev-parse", args.commit], cwd=ROOT, capture_output=True, text=True,
                            check=True).stdout.strip()
    sc = Scratch(pathlib.Path(args.work), None if args.worktree else commit, args.tests_rev)
    code = f"the work tree on {commit[:12]}" if args.worktree else commit[:12]
    sc.seed_target()
    if args.worktree:
        if args.reuse_snapshot and (sc.work / "pristine").is_dir():
            sc.pristine = sc.work / "pristine"
        else:
            sc.snapshot_worktree()
    print(f"code {code}, tests {args.tests_rev or 'of the code'}; scratch {sc.repo}", flush=True)
    sc.lay_out()
    print(f"baseline build {sc.build():.0f} s", flush=True)
    deselect = []
    if not args.no_control:
        union = []
        for f in faults:
            union += [x for x in f[5] if x not in union]
        failed, tail, dt = sc.pytest(union, timeout=7200)
        print(f"control: {tail} ({dt:.0f} s)", flush=True)
        # -x stops at the first failure: deselect it and run again until the control passes
        while failed:
            if any("::" not in x for x in failed):
                raise SystemExit(f"the control run fails outside a test (collection?): {failed} {tail}")
            deselect += failed
            print(f"  deselected (fails without a fault): {failed}", flush=True)
            failed, tail, dt = sc.pytest(union, deselect, timeout=7200)
            print(f"control: {tail} ({dt:.0f} s)", flush=True)
    rows = []
    for name, what, path, old, new, files in faults:
        sc.lay_out()
        try:
            apply(sc.repo, path, old, new)
        except RuntimeError as e:
            rows.append(dict(name=name, what=what, file=path, caught=None, by=str(e), seconds=0.0))
            print(f"{name}: {e}", flush=True)
            continue
        rebuild = path.startswith(REBUILD)
        note = ""
        if rebuild:
            note = f" (rebuilt in {sc.build():.0f} s)"
        failed, tail, dt = sc.pytest(files, deselect)
        caught = bool(failed)
        by = failed[0] if failed else ("NOT caught" if failed == [] else tail)
        rows.append(dict(name=name, what=what, file=path, caught=caught, by=by, seconds=round(dt, 1),
                         tests=[f for f in files if (sc.repo / f).is_file()]))
        print(f"{name}: {'caught by ' + by if caught else by} [{dt:.0f} s]{note}", flush=True)
        if rebuild:  # put the file back and rebuild, so that the next fault starts from clean binaries
            sc.lay_out()
            (sc.repo / path).touch()
            sc.build()
    n = sum(1 for r in rows if r["caught"])
    print()
    print(f"| fault | file | what | caught by |")
    print("|---|---|---|---|")
    for r in rows:
        by = f"`{r['by']}`" if r["caught"] else f"**{r['by']}**"
        print(f"| {r['name']} | `{r['file']}` | {r['what']} | {by} |")
    print()
    print(f"caught {n} of {len(rows)} (code {code}, tests {args.tests_rev or 'of the code'})")
    if deselect:
        print(f"deselected because they fail without a fault: {', '.join(deselect)}")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(dict(code=code, tests_rev=args.tests_rev, rows=rows,
                                                           deselected=deselect), indent=1))
    if not args.keep and sc.repo.exists():
        shutil.rmtree(sc.repo)
    return 0


if __name__ == "__main__":
    sys.exit(main())
