#!/usr/bin/env bash
# Runs all benchmarks and prints one table: name, measured, goal, met?
#
#   scripts/bench.sh            criterion (cargo bench -p hydraulic-damper), instruction counts
#                               under valgrind/callgrind if installed, and the Python rig
#                               benchmark benchmarks/bench_sweep.py if it exists
#
# Rows:
#   bare_force             median ns of physics::damping + physics::gas (criterion)
#   fmi_step               median ns of fmi2SetReal(2) + fmi2DoStep + fmi2GetReal(f) (criterion)
#   fmi_step/bare (time)   ratio of the two medians                       goal <= 1.5
#   fmi_step/bare (instr)  ratio of instructions per iteration (callgrind) goal <= 1.5
#   bench_sweep.py rows    whatever that script reports as "BENCH <name> <value> <goal> <met>"
#
# Timings depend on the machine and its load; the callgrind ratio does not (it counts instructions).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT
GOAL=1.5
rows=()

# ---- criterion ---------------------------------------------------------------------------------
cargo bench -p hydraulic-damper --bench step 2>&1 | tee "$OUT/criterion.txt" | grep -E "^step/|time:|^BENCH" || true
bare=$(awk '/^BENCH bare_force median_ns/ {print $4}' "$OUT/criterion.txt")
fmi=$(awk '/^BENCH fmi_step median_ns/ {print $4}' "$OUT/criterion.txt")
met() { awk -v x="$1" -v g="$2" 'BEGIN { print (x <= g) ? "yes" : "NO" }'; }
if [[ -n "$bare" && -n "$fmi" ]]; then
    ratio=$(awk -v a="$fmi" -v b="$bare" 'BEGIN { printf "%.2f", a / b }')
    rows+=("bare_force (median)|${bare} ns|-|-")
    rows+=("fmi_step (median)|${fmi} ns|-|-")
    rows+=("fmi_step/bare_force (time)|${ratio}x|<= ${GOAL}x|$(met "$ratio" "$GOAL")")
else
    rows+=("criterion|no result (see output above)|-|NO")
fi

# ---- instruction counts (deterministic) -------------------------------------------------------
BIN=$(ls -t target/release/deps/step-* 2>/dev/null | grep -v '\.d$' | head -1 || true)
if command -v valgrind >/dev/null && [[ -n "$BIN" ]]; then
    per_iter() { # variant -> instructions per iteration (difference of 20k and 10k iterations)
        local a b
        a=$(valgrind --tool=callgrind --callgrind-out-file="$OUT/cg.$1.a" "$BIN" --callgrind-loop "$1" 10000 2>&1 | awk '/refs:/ {gsub(",", "", $NF); print $NF}')
        b=$(valgrind --tool=callgrind --callgrind-out-file="$OUT/cg.$1.b" "$BIN" --callgrind-loop "$1" 20000 2>&1 | awk '/refs:/ {gsub(",", "", $NF); print $NF}')
        echo $(((b - a) / 10000))
    }
    ib=$(per_iter bare)
    if_=$(per_iter fmi)
    iratio=$(awk -v a="$if_" -v b="$ib" 'BEGIN { printf "%.2f", a / b }')
    rows+=("bare_force (callgrind)|${ib} instr/iter|-|-")
    rows+=("fmi_step (callgrind)|${if_} instr/iter|-|-")
    rows+=("fmi_step/bare_force (instr)|${iratio}x|<= ${GOAL}x|$(met "$iratio" "$GOAL")")
else
    rows+=("callgrind ratio|skipped (valgrind not installed)|<= ${GOAL}x|-")
fi

# ---- the Python rig benchmark ------------------------------------------------------------------
if [[ -f benchmarks/bench_sweep.py ]]; then
    PY="$ROOT/.venv/bin/python"
    [[ -x "$PY" ]] || PY=python3
    if "$PY" benchmarks/bench_sweep.py 2>&1 | tee "$OUT/sweep.txt"; then :; else
        rows+=("bench_sweep.py|failed (exit code)|-|NO")
    fi
    # Lines "BENCH <name> <measured> <goal> <met>" become rows; others are only shown above.
    while read -r _ name measured goal ok; do
        rows+=("${name}|${measured}|${goal}|${ok}")
    done < <(grep -E "^BENCH " "$OUT/sweep.txt" || true)
else
    rows+=("bench_sweep.py|not present|-|-")
fi

# ---- the table ---------------------------------------------------------------------------------
echo
printf '%-32s %-26s %-10s %s\n' "name" "measured" "goal" "met?"
printf '%-32s %-26s %-10s %s\n' "----" "--------" "----" "----"
for r in "${rows[@]}"; do
    IFS='|' read -r n m g ok <<<"$r"
    printf '%-32s %-26s %-10s %s\n' "$n" "$m" "$g" "$ok"
done
echo
echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
