#!/usr/bin/env bash
# Two builds of the fuzzy engine side by side, in the same run: fuzzy_bench of
# build A and of build B alternately for K rounds (A B, B A, A B, ...), so the
# shared machine's noise lands on both, then the medians and the B/A ratios.
# For a change that must not alter speed (a refactoring), next to the
# deterministic check: callgrind's instruction count of Engine::evaluate over
# the same inputs, and the outputs compared byte for byte.
#
#   tests/bench/fuzzy_ab.sh BUILD_A BUILD_B [--rounds K] [--rows N]
#
# A build is a CMake build directory with bin/fuzzy_bench and bin/fuzzy_tool
# (`cmake --build DIR --target fuzzy_bench fuzzy_tool`); make the "before"
# one from a worktree of the old revision.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
rounds=10
rows=10000
[[ $# -ge 2 ]] || { echo "usage: $0 BUILD_A BUILD_B [--rounds K] [--rows N]" >&2; exit 2; }
a="$(cd "$1" && pwd)"; b="$(cd "$2" && pwd)"; shift 2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --rows) rows="$2"; shift 2 ;;
    *) echo "usage: $0 BUILD_A BUILD_B [--rounds K] [--rows N]" >&2; exit 2 ;;
  esac
done
for d in "$a" "$b"; do
  for f in bin/fuzzy_bench bin/fuzzy_tool; do
    [[ -x "$d/$f" ]] || { echo "missing $d/$f: cmake --build $d --target fuzzy_bench fuzzy_tool" >&2; exit 1; }
  done
done

rules="$here/deploy/control/fuzzy_pid_rules.yaml"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$a/bin/fuzzy_tool" random-inputs "$rules" "$rows" 1 > "$work/inputs.fld"
echo "A: $a"
echo "B: $b"
echo "$rows random input rows; $rounds rounds, alternating; load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"

# Deterministic part: the outputs, and the instructions spent in Engine::evaluate.
for side in a b; do
  dir="${!side}"
  "$dir/bin/fuzzy_tool" eval "$rules" < "$work/inputs.fld" > "$work/out_$side.txt"
  if command -v valgrind >/dev/null && command -v callgrind_annotate >/dev/null; then
    valgrind --tool=callgrind --callgrind-out-file="$work/cg_$side.out" \
      "$dir/bin/fuzzy_tool" eval "$rules" < "$work/inputs.fld" > /dev/null 2>&1
    ir=$(callgrind_annotate --inclusive=yes "$work/cg_$side.out" 2>/dev/null \
      | awk '/Engine::evaluate/ && !done { gsub(",", "", $1); print $1; done = 1 }')
    echo "$side: Engine::evaluate $ir instructions over $rows inferences ($((ir / rows)) each)"
  fi
done
if cmp -s "$work/out_a.txt" "$work/out_b.txt"; then
  echo "outputs: identical over $rows rows"
else
  echo "outputs: DIFFER"
fi

for ((k = 1; k <= rounds; ++k)); do
  if ((k % 2)); then order="a b"; else order="b a"; fi
  for side in $order; do
    dir="${!side}"
    "$dir/bin/fuzzy_bench" --inputs="$work/inputs.fld" --benchmark_format=json \
      --benchmark_min_time=0.5 > "$work/${side}_$k.json" 2>/dev/null
  done
done
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$work" "$rounds" <<'PY'
import json, statistics, sys
work, rounds = sys.argv[1], int(sys.argv[2])
d = {}
for side in ("a", "b"):
    for k in range(1, rounds + 1):
        for r in json.load(open(f"{work}/{side}_{k}.json"))["benchmarks"]:
            ns = r["real_time"] * {"ns": 1, "us": 1e3, "ms": 1e6}[r["time_unit"]]
            d.setdefault(r["name"], {}).setdefault(side, []).append(ns)
print(f"\n{'benchmark':28} {'A median ns':>12} {'B median ns':>12} {'B/A median':>11} {'B/A min':>8}")
for name, v in d.items():
    a, b = v["a"], v["b"]
    print(f"{name:28} {statistics.median(a):12.1f} {statistics.median(b):12.1f} "
          f"{statistics.median(b) / statistics.median(a):11.3f} {min(b) / min(a):8.3f}")
PY
