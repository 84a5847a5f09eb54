"""Compare two builds of the FMU bit for bit (e.g. before and after a change that must not alter
the default outputs).

    .venv/bin/python scripts/compare_fmus_bitwise.py OLD.fmu NEW.fmu

Runs both through fmpy's simulate_fmu, Co-Simulation (step 0.5 ms) and Model Exchange (CVode,
rtol 1e-8), on one input (a decaying velocity through both relief valves, a displacement
sinusoid) for five parameter sets (the defaults, reliefSplit, relief off, n = 4 with nu = 1.5,
reliefSplit with X_i = 0.01), and asserts that every recorded output is the same bits. Both FMUs
must be FMI 2.0 or both FMI 3.0. About 20-40 s.
"""
import sys, numpy as np, fmpy
old, new = sys.argv[1], sys.argv[2]
t = np.linspace(0, 1, 2001)
s = 0.02 * np.sin(2 * np.pi * 3 * t)
v = 0.6 * np.sin(2 * np.pi * 5 * t) * np.exp(-3 * t) + 0.004 * np.cos(40 * t)
inp = np.array(list(zip(t, s, v)), dtype=[("time", float), ("s_rel", float), ("v_rel", float)])
outs = ["f", "f_gas", "f_damp", "p12", "p32", "p30", "beta", "valve", "lossPower", "energy", "f_rod",
        "lambda", "alpha", "p12_limit"]
n = 0
for sv in [{}, {"reliefSplit": True}, {"relief": False}, {"n": 4, "nu": 1.5}, {"reliefSplit": True, "X_i": 0.01}]:
    for kind in ["CoSimulation", "ModelExchange"]:
        kw = dict(fmi_type=kind, input=inp, output=outs, start_values=sv, stop_time=1.0, output_interval=5e-4)
        if kind == "ModelExchange":
            kw.update(solver="CVode", relative_tolerance=1e-8)
        else:
            kw.update(step_size=5e-4)
        a = fmpy.simulate_fmu(old, **kw)
        b = fmpy.simulate_fmu(new, **kw)
        for o in outs:
            x, y = np.asarray(a[o], float), np.asarray(b[o], float)
            assert x.shape == y.shape and np.array_equal(x.view(np.uint64), y.view(np.uint64)), (sv, kind, o)
        n += len(a) * len(outs)
        print(sv, kind, len(a), "rows: identical bits", "valve events:", int(np.sum(np.diff(np.asarray(a["valve"])) != 0)))
print("compared", n, "values")
