#!/usr/bin/env bash
# Installs what building, testing and running the stack needs on Debian 12,
# from Debian's archive, skipping what is already there. Run as root.
# Used by tools/test.sh and tools/run-sim.sh; safe to run again.
set -euo pipefail

packages=(
  # toolchain
  cmake g++ ninja-build pkg-config python3
  # DDS: both vendors, their code generators and tools
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools cyclonedds-dev cyclonedds-tools
  # libraries
  libeigen3-dev libyaml-cpp-dev libzstd-dev liblz4-dev libevdev-dev libtinyxml2-dev
  # command lines, JSON, the WebSocket/HTTP server (standalone asio), certificates
  libcli11-dev nlohmann-json3-dev libwebsocketpp-dev libasio-dev openssl libssl-dev
  # the campaign's tuner: a derivative-free optimiser (NLopt's BOBYQA)
  libnlopt-cxx-dev
  # deployment: systemd-analyze verifies the generated units, ip builds the test's hosts
  systemd
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev rt-tests fuzzylite can-utils iproute2 tmux
  # the frame decoder's fuzz test (libFuzzer comes with clang)
  clang
  # the VM for tests that need kernel CAN support (tests/vm/run-in-vm.sh)
  qemu-system-x86 busybox-static cpio xz-utils
  # reports
  gnuplot-nox
  # browser tests of served pages (headless, driven by tests/js's playwright-core)
  chromium
)

missing=()
for p in "${packages[@]}"; do
  # `dpkg-query` prints "install ok installed" only for a package that is fully there.
  if [[ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" != "install ok installed" ]]; then
    missing+=("$p")
  fi
done

# Node.js and npm run the tests' reference clients (tests/js: the Foxglove
# WebSocket client, the ROS 2 and MCAP decoders, the browser driver). Asked for
# by command, not by package: a machine may carry another build of Node.js
# that brings its own npm, and installing Debian's over it would conflict.
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} Debian packages present, and Node.js with npm"
  exit 0
fi

if [[ $(id -u) -ne 0 ]]; then
  echo "setup: missing packages: ${missing[*]}" >&2
  echo "setup: run as root (or: sudo apt-get install ${missing[*]})" >&2
  exit 1
fi

echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
