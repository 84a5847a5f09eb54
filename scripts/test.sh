#!/usr/bin/env bash
# Runs every test: formatting and lints, the Rust unit and importer tests, the Python tests
# (fmpy, fmutool, libcosimpy, the quarter-car rig), a short fuzz run and a short leak check.
# Sets up a fresh machine first (scripts/setup.sh).
# Then the release build and the platform tests (scripts/test-platforms.sh: win64 under wine,
# aarch64 Linux under qemu, static checks of every binary), and the whole suite runs on the
# release archive, so its glibc-2.17 linux64 .so is what is tested.
# HD_SKIP_PLATFORMS=1 skips the release build and the platform tests (a quick local run on the
# host-only FMU of scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
export RUST_BACKTRACE=0

bash scripts/setup.sh

if [ "${HD_SKIP_PLATFORMS:-0}" = 1 ]; then
  echo "== HD_SKIP_PLATFORMS=1: no release build, no platform tests"
else
  echo "== release build and platform test tools"
  HD_PLATFORMS_PREPARE_ONLY=1 bash scripts/test-platforms.sh
  export HYDRAULIC_DAMPER_FMU="$PWD/target/fmu/HydraulicDamper.fmu"
fi

echo "== cargo fmt / clippy"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings

echo "== cargo test"
cargo test --workspace

echo "== FMU-state handles passed by value, FMI 2.0 and 3.0, under valgrind (no invalid read or write)"
handles=$(cargo test -p hydraulic-damper --test state_handles --no-run 2>&1 | grep -o 'target/debug/deps/state_handles-[0-9a-f]*' | head -1)
test -x "$handles"
valgrind -q --error-exitcode=1 "$handles" -q

echo "== pytest"
.venv/bin/python -m pytest tests/python -q

echo "== fuzz (short, bounded run)"
bash scripts/fuzz.sh 30

echo "== leak check (short)"
bash scripts/leakcheck.sh 1000

echo "== leak check self-test (a planted leak must fail the check)"
if selftest=$(LEAK_SELFTEST=1 bash scripts/leakcheck.sh 3 2>&1); then
  echo "$selftest"
  echo "FAILED: scripts/leakcheck.sh passed the planted leak of LEAK_SELFTEST=1" >&2
  exit 1
fi
if ! grep -E "definitely lost: [1-9]" <<<"$selftest" >/dev/null; then
  echo "$selftest"
  echo "FAILED: the leak self-test failed, but not for the planted (definite) leak" >&2
  exit 1
fi
grep -E "definitely lost:|indirectly lost:" <<<"$selftest" | sed 's/^==[0-9]*== */  /' | head -2
echo "leak self-test OK: the planted leak fails the check"
