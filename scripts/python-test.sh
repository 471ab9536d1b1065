#!/usr/bin/env bash
# The Python package: builds its wheel, installs it into a fresh virtual environment and runs
# its pytest suite (crates/python/tests), which compares the package with the CLI binary
# bit for bit and runs the example under examples/python. Called by .ci/run after the Rust
# tests; works on a fresh Debian machine (root, PyPI reachable) and in a developer's checkout.
#
#   scripts/python-test.sh [PYTEST ARGS...]
#
# MULTIAXLE_CLI names the CLI binary to compare with (.ci/run passes the one `cargo test`
# has just built); without it the release CLI is built here.
#
# Prints how long the wheel took to build. The build and the virtual environment live in the
# workspace's target folder (CARGO_TARGET_DIR if set), so a second run reuses the compiled
# crates; the environment itself is made anew every run.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

# Pinned build and test tools; the wheel itself needs only numpy.
pins=(maturin==1.16.0 numpy==2.4.6 pytest==9.2.0)

export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"
work="$CARGO_TARGET_DIR/python-test"
rm -rf "$work"
mkdir -p "$work"

python=${PYTHON:-python3}
if ! "$python" -c 'import ensurepip, venv' 2>/dev/null; then
  # Debian's own python3 ships venv and ensurepip in a separate package.
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >/dev/null
  apt-get install -y -q python3-venv >/dev/null
fi
"$python" -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install -q --disable-pip-version-check "${pins[@]}"

# The bindings compile only with the crate's `python` feature, which `cargo clippy
# --workspace` leaves off (so that the Rust build never needs Python): lint them here.
start=$SECONDS
cargo clippy -q -p multiaxle-python --features python --lib -- -D warnings
echo "python-test: bindings linted in $((SECONDS - start)) s"

# The release profile, as `pip install ./crates/python` builds it (what users get). It does
# not reuse the test build: pyo3's macros turn on more syn features, which rebuilds serde and
# every crate above it anyway, so the dev profile would save no build and test a config
# nobody installs. The wheel and the CLI (test profile) compute the same bits (no fast-math
# anywhere), which the tests check.
start=$SECONDS
"$work/venv/bin/maturin" build --release -q -i "$py" -m crates/python/Cargo.toml --out "$work/wheels"
echo "python-test: wheel built in $((SECONDS - start)) s"
"$py" -m pip install -q --disable-pip-version-check --no-deps --no-index "$work"/wheels/multiaxle-*.whl

if [ -z "${MULTIAXLE_CLI:-}" ]; then
  cargo build --release -q -p multiaxle
  MULTIAXLE_CLI="$CARGO_TARGET_DIR/release/multiaxle"
fi
MULTIAXLE_CLI=$(realpath "$MULTIAXLE_CLI")
export MULTIAXLE_CLI
# From the target folder, so that `import multiaxle` can only find the installed wheel.
cd "$work"
"$py" -m pytest -q -p no:cacheprovider "$root/crates/python/tests" "$@"
