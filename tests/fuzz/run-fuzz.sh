#!/usr/bin/env bash
# Builds every fuzz target (tests/fuzz/CMakeLists.txt, chassis_fuzz_target)
# with clang (libFuzzer, AddressSanitizer, UndefinedBehaviorSanitizer) in a
# build folder of its own, and runs each in turn for a bounded time from its
# seeds. Exit status 0: no finding.
#
#   tests/fuzz/run-fuzz.sh BUILD_DIR [SECONDS] [TARGET...]
#       SECONDS per target (default 20); TARGETs: only these (default: all)
#
# Prints, per target, the executions, the rate and the corpus size. A finding
# leaves its input as BUILD_DIR/TARGET-crash-* (or -leak-, -timeout-, -oom-):
# fix it, copy the input into tests/fuzz/corpus/TARGET/, and the target's
# corpus unit test (TARGET_corpus_test) replays it in every build from then on.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
src="$(cd "$here/../.." && pwd)"
build="${1:?usage: run-fuzz.sh BUILD_DIR [SECONDS] [TARGET...]}"
seconds="${2:-20}"
shift $(( $# >= 2 ? 2 : $# ))
only=("$@")
command -v clang++ >/dev/null || { echo "fuzz: clang++ is missing (apt-get install clang)" >&2; exit 1; }

# -O1 and line tables only: the sanitizers' reports keep file and line, and
# the build takes a fraction of RelWithDebInfo's time.
echo "fuzz: configuring the clang build in $build"
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_C_FLAGS="-O1 -gline-tables-only" -DCMAKE_CXX_FLAGS="-O1 -gline-tables-only" \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCHASSIS_FUZZ=ON -DCHASSIS_BUILD_BENCHMARKS=OFF >/dev/null
list="$build/tests/fuzz_targets.txt"
[[ -s "$list" ]] || { echo "fuzz: no targets listed in $list" >&2; exit 1; }

targets=()
while read -r name _; do
  if ((${#only[@]} == 0)) || [[ " ${only[*]} " == *" $name "* ]]; then targets+=("$name"); fi
done <"$list"
((${#targets[@]} > 0)) || { echo "fuzz: none of '${only[*]}' is a target (see $list)" >&2; exit 1; }
echo "fuzz: building ${targets[*]}"
cmake --build "$build" --target "${targets[@]}" -j "${JOBS:-$(nproc)}"

summary=()
failed=0
while read -r name max_len seeds; do
  [[ " ${targets[*]} " == *" $name "* ]] || continue
  bin="$build/tests/$name"
  work="$build/corpus/$name"
  gen="$build/seeds/$name"
  rm -rf "$gen"
  mkdir -p "$work" "$gen"
  # Seeds the target generates itself (CDR samples, MCAP files), then the listed ones.
  CHASSIS_FUZZ_WRITE_SEEDS="$gen" "$bin" >/dev/null 2>&1 || { echo "fuzz: $name could not write its seeds" >&2; exit 1; }
  dirs=("$gen")
  IFS='|' read -r -a listed <<<"$seeds"
  for s in "${listed[@]}"; do
    if [[ -d "$s" ]]; then
      dirs+=("$s")
    elif [[ -f "$s" ]]; then
      cp "$s" "$gen/"
    fi
  done
  echo "fuzz: $name for $seconds s (max_len $max_len, seeds: ${listed[*]/#$src\//})"
  log="$build/$name.log"
  # -timeout: one input taking longer is a hang; ASan's leak check runs at exit.
  # New inputs go to the first folder (the work corpus); the others only seed it.
  set +e
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
    "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len="$max_len" \
    -print_final_stats=1 -artifact_prefix="$build/$name-" "$work" "${dirs[@]}" >"$log" 2>&1
  rc=$?
  set -e
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  corpus=$(find "$work" -type f | wc -l)
  if ((rc != 0)); then
    failed=1
    echo "fuzz: $name FOUND SOMETHING (exit $rc); the log's end:" >&2
    tail -n 40 "$log" >&2
    summary+=("$(printf '%-20s %10s %8s/s %7s  FINDING (%s)' "$name" "${runs:-?}" "${rate:-?}" "$corpus" "$log")")
  else
    summary+=("$(printf '%-20s %10s %8s/s %7s' "$name" "${runs:-?}" "${rate:-?}" "$corpus")")
  fi
done <"$list"

echo
printf 'fuzz: %-14s %10s %10s %7s\n' "target" "runs" "rate" "corpus"
for line in "${summary[@]}"; do echo "fuzz: $line"; done
if ((failed)); then
  echo "fuzz: a target found something (inputs: $build/*-crash-* and the like)" >&2
  exit 1
fi
echo "fuzz: no finding, ${#summary[@]} targets, $seconds s each"
