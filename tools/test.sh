#!/usr/bin/env bash
# Builds everything and runs every test: the README's test command, and what
# CI runs (.ci/run). Installs missing Debian packages first (needs root then).
#
#   tools/test.sh                 # all tests (unit, integration, fuzz, vm)
#   BUILD_DIR=out tools/test.sh   # another build folder
#   CHASSIS_WERROR=ON             # warnings are errors (CI sets it)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$here/build}"
jobs="${JOBS:-$(nproc)}"

"$here/tools/setup-debian.sh"

echo "test: configuring in $build"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCHASSIS_WERROR="${CHASSIS_WERROR:-OFF}" >/dev/null
echo "test: building ($jobs jobs)"
cmake --build "$build" -j "$jobs"

# The Foxglove-library reader test (tests/js) needs its npm packages; without
# Node.js it skips with a message.
if command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1; then
  echo "test: installing tests/js packages (npm ci)"
  (cd "$here/tests/js" && npm ci --no-audit --no-fund >/dev/null) ||
    echo "test: npm ci failed in tests/js; the Foxglove-library reader test will skip"
else
  echo "test: Node.js/npm not found; the Foxglove-library reader test will skip"
fi

echo "test: running unit and integration tests"
ctest --test-dir "$build" -L 'unit|integration' -j "$jobs" --output-on-failure --timeout 300

# Every fuzz target (tests/fuzz/README.md) under libFuzzer, each for a bounded
# time, in a build of its own with clang and the sanitizers.
"$here/tests/fuzz/run-fuzz.sh" "$build/fuzz" "${FUZZ_SECONDS:-20}"

# What needs a kernel CAN stack: in one VM boot on a kernel without CAN
# (tests/vm/can-tests.sh; the Debian kernel is fetched once into
# ~/.cache/chassis-vm), on the host itself when its kernel has CAN.
echo "test: running the vm tests"
ctest --test-dir "$build" -L vm --output-on-failure
