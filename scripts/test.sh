#!/usr/bin/env bash
# Runs every test: formatting and lints, the Rust unit and importer tests, the Python tests
# (fmpy, fmutool, libcosimpy, the quarter-car rig), a short fuzz run and a short leak check.
# Sets up a fresh machine first (scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
export RUST_BACKTRACE=0

bash scripts/setup.sh

echo "== cargo fmt / clippy"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings

echo "== cargo test"
cargo test --workspace

echo "== pytest"
.venv/bin/python -m pytest tests/python -q

echo "== fuzz (short, bounded run)"
bash scripts/fuzz.sh 30

echo "== leak check (short)"
bash scripts/leakcheck.sh 1000
