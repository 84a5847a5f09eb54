#!/usr/bin/env bash
# Installs everything the FMU, the rig and the tests need on a fresh machine (Debian with the
# Rust toolchain, gcc and Python 3.11), then builds target/fmu/HydraulicDamper.fmu.
# Idempotent: a second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian packages: libclang-dev for fmi-sys's bindgen, valgrind for the leak check.
need=()
for pkg in libclang-dev valgrind; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}"
fi

# The Python venv with the pinned requirements (re-installed when requirements.txt changes).
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
stamp=.venv/.requirements.sha256
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  .venv/bin/pip install -q --upgrade pip
  .venv/bin/pip install -q -r requirements.txt
  echo "$want" > "$stamp"
fi

# The FMU.
cargo run -q -p build-fmu --release
