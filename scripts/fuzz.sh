#!/usr/bin/env bash
# Bounded run of the call-sequence fuzzers (cargo-fuzz / libFuzzer, AddressSanitizer) of the
# FMU's C ABI: call_sequence drives the fmi2* functions, call_sequence3 the fmi3* ones (both on
# the shared harness in fuzz/src/, see docs/robustness.md).
# Usage: scripts/fuzz.sh [seconds=30] [target=both] [extra libFuzzer args]
# Without a target (or with "both") the two targets share the time: call_sequence gets
# seconds - seconds/2, call_sequence3 seconds/2 (scripts/test.sh: `fuzz.sh 30` = 15 s + 15 s).
#
# Works on the stable toolchain: cargo-fuzz passes -Zsanitizer=address and other -Z flags,
# which stable rustc accepts with RUSTC_BOOTSTRAP=1 (no nightly needed). Installs cargo-fuzz
# if it is missing. New corpus entries go to fuzz/corpus-work/<target>/ (ignored by git); the
# committed seeds in fuzz/corpus/<target>/ are only read. Exits non-zero when a fuzzer finds a
# crash, with the reproducer under fuzz/artifacts/<target>/, or when one of the reproducers of
# bugs found before (fuzz/regressions/<target>/) fails. Prints the number of executions and
# appends one line per target and run (UTC time, commit, target, duration, libFuzzer args,
# executions, corpus, result) to $FUZZ_LOG (default docs/fuzz-log.txt, committed: the numbers
# in docs/robustness.md and the README come from it; FUZZ_LOG= disables it). With -jobs=N the
# executions of the job logs (fuzz-<i>.log) are added up.
set -euo pipefail
cd "$(dirname "$0")/.."

secs=${1:-30}
target=${2:-both}
shift $(( $# > 2 ? 2 : $# ))

export RUSTC_BOOTSTRAP=1
# The machine's toolchain is stable; do not pick up a nightly that happens to be installed.
if command -v rustup >/dev/null 2>&1 && [ -z "${RUSTUP_TOOLCHAIN:-}" ]; then
  export RUSTUP_TOOLCHAIN=stable
fi

if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "fuzz.sh: installing cargo-fuzz"
  cargo install cargo-fuzz --locked
fi
# fmi-sys generates its bindings with bindgen, which needs libclang (scripts/setup.sh installs it).
if ! { /sbin/ldconfig -p 2>/dev/null | grep -q libclang || ls /usr/lib/llvm-*/lib/libclang*.so* >/dev/null 2>&1; }; then
  echo "fuzz.sh: warning: libclang not found (fmi-sys's bindgen needs it): run scripts/setup.sh" >&2
fi

fuzz_log=${FUZZ_LOG-docs/fuzz-log.txt}
overall=0

# run_target TARGET SECONDS [libFuzzer args]: the reproducers, then the bounded run.
run_target() {
local target=$1 secs=$2
shift 2
local work log bin rc execs corpus_n n_reg result rev classes t_run t_end f n
local failed_regressions=()
work=fuzz/corpus-work/$target
mkdir -p "$work" "fuzz/artifacts/$target"
log=fuzz/artifacts/$target/last-run.log

echo "fuzz.sh: fuzzing $target for $secs s"

# First the reproducers of bugs found so far (fuzz/regressions/<target>/): each must pass.
bin=fuzz/target/x86_64-unknown-linux-gnu/release/$target
failed_regressions=()
if [ -d "fuzz/regressions/$target" ]; then
  for f in "fuzz/regressions/$target"/*; do
    [ -f "$f" ] || continue
    if env -u FUZZ_KNOWN_BUGS "$bin" "$f" >"fuzz/artifacts/$target/regression.log" 2>&1; then
      echo "fuzz.sh: regression $(basename "$f"): ok"
    else
      failed_regressions+=("$f")
      echo "fuzz.sh: regression $(basename "$f"): FAILED: $(grep -A1 panicked "fuzz/artifacts/$target/regression.log" | tail -1 | cut -c1-300)" >&2
    fi
  done
fi

# While reproducers still fail (bugs not fixed yet), the random phase treats those known bug
# classes (and only those) as the end of an input instead of a crash, so that it keeps looking
# for new bugs.
if [ ${#failed_regressions[@]} -gt 0 ]; then
  classes=$(for f in "${failed_regressions[@]}"; do
    FUZZ_KNOWN_BUGS=all "$bin" "$f" 2>&1 | sed -n 's/^call_sequence: known bug \([A-Za-z]*\) hit.*/\1/p'
  done | sort -u | paste -sd, -)
  if [ -n "$classes" ]; then
    export FUZZ_KNOWN_BUGS=$classes
    echo "fuzz.sh: known bugs not fixed yet: fuzzing with FUZZ_KNOWN_BUGS=$classes"
  fi
fi

rm -f fuzz-[0-9]*.log fuzz/fuzz-[0-9]*.log
t_run=$(date +%s)
set +e
cargo fuzz run --fuzz-dir fuzz "$target" "$work" "fuzz/corpus/$target" -- \
  -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
  -print_final_stats=1 "$@" >"$log" 2>&1
rc=$?
set -e

t_end=$(date +%s)
# The last stat line of each process (the main log; with -jobs, each job's fuzz-<i>.log).
execs=0
for f in "$log" fuzz-[0-9]*.log fuzz/fuzz-[0-9]*.log; do
  [ -f "$f" ] || continue
  n=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$f" | grep -o '[0-9]*$' | tail -1)
  execs=$((execs + ${n:-0}))
done
grep '^stat::' "$log" || true
corpus_n=$(ls "$work" | wc -l)
echo "fuzz.sh: $target: $execs executions in $((t_end - t_run)) s (-max_total_time=$secs), corpus $corpus_n entries (+ $(ls "fuzz/corpus/$target" | wc -l) seeds)"
if [ -n "$fuzz_log" ]; then
  n_reg=$(find "fuzz/regressions/$target" -type f 2>/dev/null | wc -l)
  if [ $rc -ne 0 ]; then result="CRASH (exit $rc, see fuzz/artifacts/$target/)";
  elif [ ${#failed_regressions[@]} -gt 0 ]; then result="regressions FAILED (${#failed_regressions[@]})";
  else result="ok: no crash, no finding"; fi
  rev=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
  if [ -n "$(git status --porcelain -- fmi-layer fmu-src fuzz 2>/dev/null | grep -v '^??' || true)" ]; then rev="$rev+uncommitted-fmi-layer-fmu-src-or-fuzz"; fi
  printf '%s  commit %s  %s  %ss  args "%s"  executions %s  corpus %s  regressions %s/%s passed  %s\n' \
    "$(date -u +%Y-%m-%dT%H:%M:%SZ)" "$rev" "$target" "$((t_end - t_run))" "$*" "$execs" \
    "$corpus_n" "$((n_reg - ${#failed_regressions[@]}))" "$n_reg" "$result" >>"$fuzz_log"
  echo "fuzz.sh: appended this run to $fuzz_log"
fi
if [ $rc -ne 0 ]; then
  echo "fuzz.sh: the fuzzer found a crash (exit $rc); its output ($log), last 60 lines:" >&2
  tail -n 60 "$log" >&2
  ls -1 "fuzz/artifacts/$target" >&2 || true
  echo "reproduce: RUSTC_BOOTSTRAP=1 FUZZ_TRACE=1 $bin fuzz/artifacts/$target/<crash-file>" >&2
fi
if [ ${#failed_regressions[@]} -gt 0 ]; then
  echo "fuzz.sh: ${#failed_regressions[@]} regression input(s) FAILED (bugs in the FMU, see docs/robustness.md); reproduce with" >&2
  echo "  RUSTC_BOOTSTRAP=1 FUZZ_TRACE=1 $bin ${failed_regressions[0]}" >&2
  return 1
fi
return $rc
}

t0=$(date +%s)
if [ "$target" = both ]; then
  cargo fuzz build --fuzz-dir fuzz
else
  cargo fuzz build --fuzz-dir fuzz "$target"
fi
t1=$(date +%s)
echo "fuzz.sh: build took $((t1 - t0)) s"
if [ "$target" = both ]; then
  run_target call_sequence $((secs - secs / 2)) "$@" || overall=1
  run_target call_sequence3 $((secs / 2)) "$@" || overall=1
else
  run_target "$target" "$secs" "$@" || overall=$?
fi
exit $overall
