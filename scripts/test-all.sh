#!/usr/bin/env bash
# Sets up everything the tests need on a fresh machine, then runs every test.
# Idempotent: a second run skips what is already installed.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

# System packages: C/C++ compilers for the rigs, valgrind, Python venv support.
need=()
for pkg in gcc g++ valgrind python3-venv binutils fonts-dejavu-core; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}"
  else
    sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}"
  fi
fi

# Python venv with the FMI importers and pytest, from PyPI.
venv="$root/.venv"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q --upgrade pip >/dev/null
"$venv/bin/python" -m pip install -q -r tests/python/requirements.txt

# Build the library, the tool and the FMUs, then run every test.
cargo build --release --workspace --all-targets
# The packager as the workspace build made it (`cargo run -p fmu` would build it again with
# the library's features of the fmu package alone, and the test build after it would then
# rebuild the library: a cdylib has one fingerprint in target/release whatever its features).
"${CARGO_TARGET_DIR:-target}/release/fmu" --no-run
cargo test --release --workspace
# Windows, old-glibc Linux and ARM binaries into the same FMUs, each loaded and run on its
# platform (Wine, qemu-user); sets up its own toolchains. The Python tests then run on them.
bash scripts/cross-check.sh
if ls tests/python/test_*.py >/dev/null 2>&1; then
  "$venv/bin/python" -m pytest -q tests/python
fi
echo "all test suites passed"
