#!/usr/bin/env bash
# Byte-identity check for refactors: builds BASE_REV and the working tree (release), runs
# `multiaxle simulate` for every shipped scenario with each controller and `multiaxle paper`
# with both, and compares the output folders file by file.
#
#   scripts/same-outputs.sh BASE_REV [CONTROLLER ...]
#
# Default controllers: edrive mdrive edrive-wls both. VEHICLES (default: paper-8x8 car-2axle)
# are the vehicles every scenario runs on (the car takes paths the 8-axle vehicle never does,
# such as lag-free actuators). Exit 0 when everything is identical,
# 1 with the differing files listed otherwise. Temporary builds live in a temp dir that is
# removed on exit; with $SAME_OUTPUTS_CACHE set, the base checkout and its build are kept
# there (one folder per revision) and reused by the next call.
set -euo pipefail
cd "$(dirname "$0")/.."

base=${1:?usage: scripts/same-outputs.sh BASE_REV [CONTROLLER ...]}
shift
controllers=("$@")
[ ${#controllers[@]} -gt 0 ] || controllers=(edrive mdrive edrive-wls both)

work=$(mktemp -d)
rev=$(git rev-parse --verify "$base^{commit}")
if [ -n "${SAME_OUTPUTS_CACHE:-}" ]; then
  base_dir="$SAME_OUTPUTS_CACHE/$rev"
else
  base_dir="$work/base"
fi
trap 'rm -rf "$work"' EXIT

if [ ! -f "$base_dir/.same-outputs-checkout" ]; then
  rm -rf "$base_dir"
  mkdir -p "$base_dir"
  git archive "$rev" | tar -x -C "$base_dir"
  touch "$base_dir/.same-outputs-checkout"
fi
echo "building $base and the working tree (release)…" >&2
cargo build --release --quiet --manifest-path "$base_dir/Cargo.toml" -p multiaxle
cargo build --release --quiet -p multiaxle
old="$base_dir/target/release/multiaxle"
new="target/release/multiaxle"

# Run from the base checkout and from here, so relative scenario paths resolve in each tree.
run_both() {
  local name=$1
  shift
  (cd "$base_dir" && "$old" "$@" --out "$work/old/$name" >/dev/null)
  "$new" "$@" --out "$work/new/$name" >/dev/null
}

read -r -a vehicles <<<"${VEHICLES:-paper-8x8 car-2axle}"
for vehicle in "${vehicles[@]}"; do
  for scenario in scenarios/*.toml; do
    stem=$(basename "$scenario" .toml)
    for c in "${controllers[@]}"; do
      run_both "$vehicle-$stem-$c" simulate "$scenario" --vehicle "$vehicle" --controller "$c"
    done
  done
done
run_both paper paper

if diff -r -q "$work/old" "$work/new"; then
  n=$(find "$work/new" -type f | wc -l)
  echo "identical: $n files (${#vehicles[@]} vehicles × ${#controllers[@]} controllers × $(ls scenarios/*.toml | wc -l) scenarios + paper)"
else
  echo "outputs differ from $base (files listed above)" >&2
  exit 1
fi
