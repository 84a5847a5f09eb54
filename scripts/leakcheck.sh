#!/usr/bin/env bash
# Leak check of the shipped FMU binary under valgrind: tests/leak/leak_cycles.c dlopens
# binaries/linux64/HydraulicDamper.so from target/fmu/HydraulicDamper.fmu and runs CYCLES
# cycles, each with a Co-Simulation instance (parameters + inputs / steps / FMU state
# get-serialize-deserialize-set-free / free) and a Model Exchange instance (parameters / init /
# event iteration / continuous-time mode with derivatives, event indicators, states / FMU state
# round trip / free), then as many FMI 3.0 cycles (tests/leak/leak_fmi3.c, the binary
# binaries/x86_64-linux/HydraulicDamper.so of target/fmu/HydraulicDamper-fmi3.fmu: CS and ME
# instances, FMU states serialized/deserialized/corrupted, derivatives, refused instantiations
# and other error paths). Fails (non-zero exit) on any "definitely", "indirectly" or "possibly lost" byte,
# on any other valgrind error (invalid read/write, uninitialised value) and on any unexpected
# status. Then runs the self-test: LEAK_SELFTEST=1 leaks the last instances on purpose, and the
# same valgrind check must fail on it (2 cycles, about 1 s); LEAK_NO_SELFTEST=1 skips it.
# Usage: scripts/leakcheck.sh [cycles=1000]
# LEAK_SELFTEST=1 makes the C program skip its last fmi2FreeInstance and fmi3FreeInstance calls: the check must then
# fail with a definite loss (the script's own self-test, above, runs exactly that).
set -euo pipefail
cd "$(dirname "$0")/.."
cycles=${1:-1000}

command -v valgrind >/dev/null || { echo "leakcheck.sh: valgrind missing (scripts/setup.sh installs it)" >&2; exit 2; }
command -v gcc >/dev/null || { echo "leakcheck.sh: gcc missing" >&2; exit 2; }

cargo run -q -p build-fmu --release >/dev/null
fmu=target/fmu/HydraulicDamper.fmu
work=target/leakcheck
rm -rf "$work"
mkdir -p "$work/fmu"
python3 - "$fmu" "$work/fmu" <<'PY'
import sys, zipfile
zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2])
PY
so=$work/fmu/binaries/linux64/HydraulicDamper.so
guid=$(python3 - "$work/fmu/modelDescription.xml" <<'PY'
import sys, xml.etree.ElementTree as ET
print(ET.parse(sys.argv[1]).getroot().attrib["guid"])
PY
)
fmu3=target/fmu/HydraulicDamper-fmi3.fmu
mkdir -p "$work/fmu3"
python3 - "$fmu3" "$work/fmu3" <<'PY'
import sys, zipfile
zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2])
PY
so3=$work/fmu3/binaries/x86_64-linux/HydraulicDamper.so
token=$(python3 - "$work/fmu3/modelDescription.xml" <<'PY'
import sys, xml.etree.ElementTree as ET
print(ET.parse(sys.argv[1]).getroot().attrib["instantiationToken"])
PY
)
gcc -std=c11 -O1 -g -Wall -Wextra -Werror -o "$work/leak_cycles" tests/leak/leak_cycles.c \
  tests/leak/leak_fmi3.c -ldl

log=$work/valgrind.log
t0=$(date +%s)
set +e
valgrind --leak-check=full --show-leak-kinds=definite,indirect,possible \
  --errors-for-leak-kinds=definite,indirect,possible --error-exitcode=99 \
  --log-file="$log" "$work/leak_cycles" "$so" "$guid" "$cycles" "$so3" "$token"
rc=$?
set -e
t1=$(date +%s)

sed -n '/HEAP SUMMARY/,$p' "$log" | sed 's/^==[0-9]*== //'
echo "leakcheck.sh: $cycles FMI 2.0 + $cycles FMI 3.0 cycles under valgrind in $((t1 - t0)) s, exit $rc (log: $log)"
if [ $rc -ne 0 ]; then
  echo "leakcheck.sh: FAILED" >&2
  grep -E "definitely lost|indirectly lost|possibly lost|Invalid|uninitialised|ERROR SUMMARY" "$log" >&2 || true
  exit 1
fi
# Belt and braces: the summary itself must show no definite, indirect or possible loss.
if grep -E "(definitely|indirectly|possibly) lost: [1-9]" "$log" >/dev/null; then
  echo "leakcheck.sh: FAILED: definite, indirect or possible loss" >&2
  exit 1
fi
echo "leakcheck.sh: OK: no definitely, indirectly or possibly lost bytes, no valgrind errors"

# Self-test: the check must catch a leak (the last CS and ME instances are not freed), of
# either standard: LEAK_SELFTEST=fmi2 leaks only the FMI 2.0 instances, =fmi3 only the FMI 3.0
# ones (2 cycles each, about 3 s).
if [ -z "${LEAK_NO_SELFTEST:-}" ]; then
  for which in fmi2 fmi3; do
    slog=$work/valgrind-selftest-$which.log
    t2=$(date +%s)
    set +e
    LEAK_SELFTEST=$which valgrind --leak-check=full --show-leak-kinds=definite,indirect \
      --errors-for-leak-kinds=definite,indirect --error-exitcode=99 \
      --log-file="$slog" "$work/leak_cycles" "$so" "$guid" 2 "$so3" "$token" >/dev/null
    src=$?
    set -e
    t3=$(date +%s)
    lost=$(grep -E "definitely lost:" "$slog" | sed 's/^==[0-9]*== *//')
    if [ $src -eq 99 ] && grep -E "definitely lost: [1-9]" "$slog" >/dev/null; then
      echo "leakcheck.sh: self-test OK: the planted $which leak is caught in $((t3 - t2)) s (exit $src; $lost)"
    else
      echo "leakcheck.sh: self-test FAILED: a planted $which leak was not reported (exit $src; $lost; log $slog)" >&2
      exit 1
    fi
  done
fi
