#!/usr/bin/env bash
# Speed of two revisions side by side on this machine: builds BASE_REV and HEAD_REV (default:
# the working tree) in release mode, then runs the same commands with each binary
# alternately, ROUNDS times, and prints per command the min and median of each side and the
# ratio base / new of the minima (> 1: the new side is faster). Alternating in one script
# keeps a shared, noisy machine fair to both.
#
#   scripts/bench-compare.sh BASE_REV [HEAD_REV]
#
# Environment:
#   ROUNDS=5            rounds of alternation (wall mode)
#   MODE=wall           wall: wall-clock seconds; callgrind: instruction counts under
#                       `valgrind --tool=callgrind` (one round, repeatable on a loaded machine),
#                       for the whole command and inside `multiaxle_sim::run::run`
#   SAME_OUTPUTS_CACHE  folder of kept checkouts and builds, one per revision, shared with
#                       scripts/same-outputs.sh (default: a temporary folder)
#
# Commands: the rows of `multiaxle bench` (wall of `run()` alone, settled plant and controller
# built, no outputs), `multiaxle simulate` of the 8-axle E-drive DLC with its outputs (CSV,
# SVG, summary), and `multiaxle simulate` of the 2-axle car's DLC with each drive.
set -euo pipefail
cd "$(dirname "$0")/.."

base=${1:?usage: scripts/bench-compare.sh BASE_REV [HEAD_REV]}
head=${2:-}
rounds=${ROUNDS:-5}
mode=${MODE:-wall}
command -v python3 >/dev/null || { echo "python3 is needed" >&2; exit 1; }
[ "$mode" != callgrind ] || command -v valgrind >/dev/null || { echo "valgrind is needed" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# A checkout of REV with its release binary; prints the checkout's folder.
checkout() {
  local rev dir
  rev=$(git rev-parse --verify "$1^{commit}")
  if [ -n "${SAME_OUTPUTS_CACHE:-}" ]; then dir="$SAME_OUTPUTS_CACHE/$rev"; else dir="$work/$rev"; fi
  if [ ! -f "$dir/.same-outputs-checkout" ]; then
    rm -rf "$dir"
    mkdir -p "$dir"
    git archive "$rev" | tar -x -C "$dir"
    touch "$dir/.same-outputs-checkout"
  fi
  echo "building $1 ($rev) …" >&2
  cargo build --release --quiet --manifest-path "$dir/Cargo.toml" --bin multiaxle >&2
  echo "$dir"
}

base_dir=$(checkout "$base")
if [ -n "$head" ]; then
  new_dir=$(checkout "$head")
else
  echo "building the working tree …" >&2
  cargo build --release --quiet --bin multiaxle
  new_dir=$(pwd)
fi

python3 - "$work" "$rounds" "$mode" "$base_dir" "$new_dir" <<'EOF'
import json, os, re, statistics, subprocess, sys, time

work, rounds, mode, base_dir, new_dir = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
sides = {"base": base_dir, "new": new_dir}
dlc = "scenarios/dlc-80kmh-mu04.toml"
simulate = {
    "simulate 8x8 dlc edrive (outputs)": ["simulate", dlc, "--controller", "edrive"],
    "simulate car dlc edrive (outputs)": ["simulate", dlc, "--vehicle", "car-2axle", "--controller", "edrive"],
    "simulate car dlc mdrive (outputs)": ["simulate", dlc, "--vehicle", "car-2axle", "--controller", "mdrive"],
}
results = {}  # (command, side) -> list of values


def add(name, side, value):
    results.setdefault((name, side), []).append(value)


def binary(side):
    return os.path.join(sides[side], "target/release/multiaxle")


def wall_round(side, r):
    out = subprocess.run([binary(side), "bench", "--json", "--repeat", "1"], cwd=sides[side],
                         check=True, capture_output=True, text=True).stdout
    for row in json.loads(out):
        add(f"bench {row['name']} [s]", side, row["wall_seconds"])
        add(f"bench {row['name']} [ns/tire-step]", side, row["ns_per_tire_step"])
    for name, args in simulate.items():
        t0 = time.perf_counter()
        subprocess.run([binary(side), *args, "--out", f"{work}/{side}-{r}"], cwd=sides[side],
                       check=True, capture_output=True)
        add(name + " [s]", side, time.perf_counter() - t0)


def callgrind(side, name, args):
    out = f"{work}/cg-{side}-{len(results)}.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", binary(side),
                    *args], cwd=sides[side], check=True, capture_output=True)
    total = None
    for line in open(out):
        if line.startswith("summary:") or line.startswith("totals:"):
            total = int(line.split()[1])
    add(name + " [Ir]", side, total)
    ann = subprocess.run(["callgrind_annotate", "--inclusive=yes", out], check=True,
                         capture_output=True, text=True).stdout
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+)\s.*multiaxle_sim::run::run[^:]", line + " ")
        if m:
            add(name + " inside run() [Ir]", side, int(m.group(1).replace(",", "")))
            break


for r in range(1, rounds + 1 if mode == "wall" else 2):
    print(f"round {r}", file=sys.stderr)
    for side in ("base", "new"):
        if mode == "wall":
            wall_round(side, r)
        else:
            for name, args in simulate.items():
                callgrind(side, name, [*args, "--out", f"{work}/{side}-{r}"])

names = sorted({n for (n, _) in results})
print(f"{'command':48} {'base min':>11} {'base med':>11} {'new min':>11} {'new med':>11} {'base/new':>8}")
for n in names:
    b, x = results.get((n, "base"), []), results.get((n, "new"), [])
    if not b or not x:
        continue
    fmt = (lambda v: f"{v:11.4g}") if mode == "wall" else (lambda v: f"{v:11d}")
    print(f"{n:48} {fmt(min(b))} {fmt(statistics.median(b))} {fmt(min(x))} "
          f"{fmt(statistics.median(x))} {min(b) / min(x):8.3f}")
EOF
