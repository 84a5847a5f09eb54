#!/usr/bin/env bash
# Simulate HydraulicDamper.fmu with fmi-sim (rust-fmi's command-line co-simulation master) on a
# sampled input and compare its outputs with fmpy's and with the paper's equations
# (scripts/compare_outputs.py: relative tolerance 5e-14 against fmpy, 1e-9 against the paper).
# Then the same for HydraulicDamper-fmi3.fmu in fmi-sim's FMI 3.0 mode: Co-Simulation on the same
# input and cases, against fmpy's FMI 3.0 run and the paper (the same tolerances) and against
# fmi-sim's FMI 2.0 result (5e-14); and Model Exchange (fmi-sim's forward Euler with event
# handling) of both FMUs, FMI 3.0 against FMI 2.0 (5e-14: the same importer, solver and binary).
#
# Usage: scripts/fmi-sim-check.sh [FMU [FMU3]]
#   (default: target/fmu/HydraulicDamper.fmu; FMU3: the -fmi3.fmu next to FMU; FMU3=none skips it)
#
# Installs fmi-sim 0.7.0 from crates.io into target/tools/ if it is not there yet (about 3
# minutes on 2 cores); its build directory is target/tools-build, never the workspace's target
# directory, so this also works when started from inside `cargo test`.
# Needs the Python venv .venv (pip install -r requirements.txt) for fmpy; PYTHON overrides it.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
fmu=$(realpath "${1:-$root/target/fmu/HydraulicDamper.fmu}")
fmu3=${2:-${fmu%.fmu}-fmi3.fmu}
tools=$root/target/tools
fmisim=$tools/bin/fmi-sim
version=0.7.0
python=${PYTHON:-$root/.venv/bin/python}
[ -x "$python" ] || python=python3
export RUST_BACKTRACE=0

if [ ! -f "$fmu" ]; then
    echo "fmi-sim-check: $fmu does not exist; build it with: cargo run -p build-fmu --release" >&2
    exit 1
fi

# (fmi-sim prints its --version through an error and exits non-zero)
have=$("$fmisim" --version 2>&1 || true)
if [[ "$have" != *"fmi-sim $version"* ]]; then
    echo "fmi-sim-check: installing fmi-sim $version into $tools"
    t0=$(date +%s)
    CARGO_TARGET_DIR=$root/target/tools-build \
        cargo install fmi-sim --version "$version" --root "$tools"
    echo "fmi-sim-check: building fmi-sim took $(( $(date +%s) - t0 )) s"
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

stop=1.0
interval=0.001

# A sampled displacement with its exact velocity, every 4 ms (both importers interpolate
# linearly between the samples): up to 0.6 s z(t) = 0.03 sin(2π·1.5 t) + 0.004 sin(2π·11 t),
# whose velocity crosses zero repeatedly (both relief regimes), then the slow and small
# z(t) = 0.0008 sin(2π·1.5 t) that keeps the relief valves closed.
"$python" - "$work/inputs.csv" "$stop" <<'EOF'
import math, sys
path, stop = sys.argv[1], float(sys.argv[2])
w1, w2 = 2 * math.pi * 1.5, 2 * math.pi * 11.0
with open(path, "w") as fh:
    fh.write("time,s_rel,v_rel\n")
    n = int(round(stop / 0.004))
    for i in range(n + 1):
        t = i * 0.004
        if t < 0.6:
            s = 0.03 * math.sin(w1 * t) + 0.004 * math.sin(w2 * t)
            v = 0.03 * w1 * math.cos(w1 * t) + 0.004 * w2 * math.cos(w2 * t)
        else:
            s, v = 0.0008 * math.sin(w1 * t), 0.0008 * w1 * math.cos(w1 * t)
        fh.write(f"{t!r},{s!r},{v!r}\n")
EOF

status=0
# sim LABEL FMU INTERFACE [KEY=VALUE ...]: fmi-sim on FMU (co-simulation or model-exchange),
# result in $work/out-LABEL.csv.
sim() {
    local label=$1 model=$2 iface=$3
    shift 3
    local init=()
    for kv in "$@"; do
        init+=(--init-values "$kv")
    done
    echo "fmi-sim-check: case $label"
    # fmi-sim prints a line per recorded time on stdout; keep it out of the log
    if ! "$fmisim" --model "$model" -i "$work/inputs.csv" -o "$work/out-$label.csv" \
        "$iface" -s 0 -f "$stop" --output-interval "$interval" "${init[@]}" \
        > "$work/stdout-$label.txt" 2> "$work/stderr-$label.txt"; then
        echo "fmi-sim-check: fmi-sim failed for case $label:" >&2
        tail -n 20 "$work/stderr-$label.txt" "$work/stdout-$label.txt" >&2
        status=1
        return 1
    fi
}
# run_case LABEL FMU [KEY=VALUE ...]: co-simulation, compared with fmpy and the paper
run_case() {
    local label=$1 model=$2
    shift 2
    local set=()
    for kv in "$@"; do
        set+=(--set "$kv")
    done
    sim "$label" "$model" co-simulation "$@" || return 0
    "$python" "$root/scripts/compare_outputs.py" --fmu "$model" --input "$work/inputs.csv" \
        --result "$work/out-$label.csv" --stop "$stop" --interval "$interval" \
        --label "fmi-sim[$label]" "${set[@]}" || status=1
}
# same_csv A B LABEL: every column of fmi-sim's result A equals B's (relative 5e-14)
same_csv() {
    "$python" - "$work/out-$1.csv" "$work/out-$2.csv" "$3" <<'EOF' || status=1
import sys
import numpy as np
a, b = (np.genfromtxt(p, delimiter=",", names=True) for p in sys.argv[1:3])
label = sys.argv[3]
if a.dtype.names != b.dtype.names or a.shape != b.shape:
    sys.exit(f"  {label}: different columns or rows: {a.dtype.names} {a.shape} vs {b.dtype.names} {b.shape}")
bad = []
for n in a.dtype.names:
    x, y = a[n], b[n]
    d = np.abs(x - y)
    scale = np.maximum(np.abs(x), np.abs(y))
    worst = float(np.max(d / np.maximum(scale, 1e-300)))
    print(f"  {label}: {n:9s} max rel. diff {worst:.2e}")
    if np.any(d > 5e-14 * scale + 1e-12):
        bad.append(n)
if bad:
    sys.exit(f"  {label}: FAILED for {bad}")
print(f"  {label}: OK, {len(a)} rows agree to 5e-14")
EOF
}

CASES=("defaults" "conventional-n4 n=4 relief=false" "modified-nu1.3 n=4 nu=1.3 k=20000 X_i=0.0025")
for c in "${CASES[@]}"; do
    read -r -a args <<<"$c"
    run_case "${args[0]}" "$fmu" "${args[@]:1}"
done

if [ "$fmu3" != none ] && [ -f "$fmu3" ]; then
    echo "fmi-sim-check: FMI 3.0: $fmu3"
    for c in "${CASES[@]}"; do
        read -r -a args <<<"$c"
        run_case "fmi3-${args[0]}" "$fmu3" "${args[@]:1}"
        if [ -f "$work/out-fmi3-${args[0]}.csv" ] && [ -f "$work/out-${args[0]}.csv" ]; then
            same_csv "fmi3-${args[0]}" "${args[0]}" "fmi-sim FMI 3.0 vs FMI 2.0 [${args[0]}]"
        fi
    done
    # Model Exchange: fmi-sim integrates energy with forward Euler and handles the valve events
    if sim me-fmi2 "$fmu" model-exchange && sim me-fmi3 "$fmu3" model-exchange; then
        same_csv me-fmi3 me-fmi2 "fmi-sim Model Exchange FMI 3.0 vs FMI 2.0"
    fi
elif [ "$fmu3" != none ]; then
    echo "fmi-sim-check: $fmu3 not found (cargo run -p build-fmu --release writes it); FMI 3.0 skipped" >&2
    status=1
fi

if [ "$status" -eq 0 ]; then
    echo "fmi-sim-check: all cases agree"
else
    echo "fmi-sim-check: FAILED" >&2
fi
exit "$status"
