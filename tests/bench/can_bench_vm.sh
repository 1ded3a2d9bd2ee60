#!/bin/sh
# can_gateway on a real kernel CAN stack, for docs/benchmarks.md: run inside
# the VM (or as root on a host whose kernel has CAN):
#
#   tests/vm/run-in-vm.sh --rw build --modules vcan,can-raw -- tests/bench/can_bench_vm.sh build
#
# 1. latency from a MotorCommands sample to its RPDO on vcan0 (kernel
#    receive timestamp), against the real can_gateway and sim processes;
# 2. sustained receive rate: cangen floods vcan0 with valid TPDOs of one
#    drive while the gateway runs; frames handled per second of the
#    gateway's CPU time, and what its socket dropped.
set -eu
build=$(realpath "$1")
src=$(cd "$(dirname "$0")/../.." && pwd)
cd "$src"
ip link add dev vcan0 type vcan
ip link set vcan0 up
export CHASSIS_DDS_DOMAIN=77
"$build/bin/sim" --config deploy/sim/sim_can.yaml > /tmp/sim.log 2>&1 &
sleep 3
CHASSIS_OPERATORS=controller "$build/bin/can_gateway" --config deploy/config/can_gateway_vcan.yaml > /tmp/gw.log 2>&1 &
gw=$!
for _ in $(seq 60); do grep -q "can_gateway ready" /tmp/gw.log && break; sleep 1; done
grep -q "can_gateway ready" /tmp/gw.log || { cat /tmp/gw.log; exit 1; }

echo "bench: latency MotorCommands -> RPDO on vcan0"
"$build/bin/can_latency" socketcan vcan0 --samples 3000 --rate 100

cpu() { awk '{print $14 + $15}' "/proc/$gw/stat"; }
hz=$(getconf CLK_TCK)
frames=200000
echo "bench: flooding vcan0 with $frames TPDO1 frames of node 0x21"
c0=$(cpu)
t0=$(date +%s.%N)
cangen vcan0 -I 1A1 -L 6 -D 2702E8030000 -g 0 -n "$frames"
t1=$(date +%s.%N)
sleep 1
c1=$(cpu)
sleep 10  # the next can.stats report
grep "can.stats" /tmp/gw.log | tail -n 1
awk -v f="$frames" -v c="$((c1 - c0))" -v hz="$hz" -v t0="$t0" -v t1="$t1" 'BEGIN {
  s = c / hz
  printf "bench: %d frames in %.2f s wall; gateway CPU %.2f s (normal traffic included): %.0f frames per CPU-second\n", f, t1 - t0, s, f / s
}'
kill "$gw" $(pidof sim)
wait 2>/dev/null || true
