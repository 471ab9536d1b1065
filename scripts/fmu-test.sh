#!/usr/bin/env bash
# The FMU check (docs/fmu.md): exports the controller and the vehicle FMU, has FMPy validate
# each and simulate each for 5 s, then couples the two in FMPy at the controller's period and
# compares the vehicle's channels with the native `multiaxle simulate ... --controller edrive`
# run of the 40 km/h step steer (crates/fmu/python/cosim_check.py).
#
# Runs on a fresh Debian machine as root: Python's venv comes from apt if missing, FMPy and
# numpy (pinned) from PyPI into a venv under target/ (kept between runs).
set -euo pipefail
cd "$(dirname "$0")/.."

FMPY_VERSION=0.3.32
NUMPY_VERSION=2.4.6
VENV=target/fmu-venv
OUT=target/fmu-test
SCENARIO=scenarios/step-steer-40kmh-mu08.toml

apt_install() {
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >/dev/null
  apt-get install -y -q "$@" >/dev/null
}

command -v python3 >/dev/null 2>&1 || apt_install python3 python3-venv
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV" 2>/dev/null || { apt_install python3-venv && python3 -m venv "$VENV"; }
fi
if ! "$VENV/bin/python" -c "import sys, fmpy, numpy; sys.exit(fmpy.__version__ != '$FMPY_VERSION' or numpy.__version__ != '$NUMPY_VERSION')" 2>/dev/null; then
  "$VENV/bin/pip" install -q --disable-pip-version-check "fmpy==$FMPY_VERSION" "numpy==$NUMPY_VERSION"
fi

# The very build `cargo test --workspace` makes (same profile and features, so in CI this is
# a no-op): the CLI binary, and the FMU library in target/debug/deps/, where the CLI finds it.
cargo test -q --workspace --no-run
BIN=target/debug/multiaxle

rm -rf "$OUT"
mkdir -p "$OUT"
"$BIN" fmu export --what controller --out "$OUT/controller.fmu"
"$BIN" fmu export --what vehicle --scenario "$SCENARIO" --out "$OUT/vehicle.fmu"

for fmu in controller vehicle; do
  echo "fmpy validate $fmu.fmu"
  "$VENV/bin/fmpy" validate "$OUT/$fmu.fmu"
  echo "fmpy simulate $fmu.fmu (5 s)"
  "$VENV/bin/fmpy" simulate "$OUT/$fmu.fmu" --stop-time 5 --output-file "$OUT/$fmu-5s.csv"
  "$VENV/bin/python" - "$OUT/$fmu-5s.csv" <<'EOF'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
last = float(rows[-1][0])
print(f"  {len(rows) - 1} rows of {len(rows[0]) - 1} outputs, last t = {last} s")
sys.exit(0 if abs(last - 5.0) < 1e-9 else 1)
EOF
done

"$BIN" simulate "$SCENARIO" --controller edrive --out "$OUT/native" >/dev/null
"$VENV/bin/python" crates/fmu/python/cosim_check.py \
  "$OUT/vehicle.fmu" "$OUT/controller.fmu" "$OUT/native/timeseries.csv"
