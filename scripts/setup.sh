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
  echo "== setup: installing Debian packages ${need[*]} (apt-get, about a minute)"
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
  echo "== setup: installing the Python packages of requirements.txt into .venv (pip, about 2 minutes; one line per package)"
  .venv/bin/pip install -q --upgrade pip
  # pip's own "Collecting ..." lines show the progress; the long "Requirement already satisfied"
  # and download-size lines are left out
  .venv/bin/pip install --progress-bar off -r requirements.txt | { grep --line-buffered -E '^(Collecting|Successfully)' || true; }
  echo "$want" > "$stamp"
fi

# The FMU.
echo "== setup: building the FMUs and SSP packages (cargo, release; a few minutes on a fresh machine)"
cargo run -p build-fmu --release 2>&1 | { grep --line-buffered -vE '^\s+(Running|Finished)' || true; }
