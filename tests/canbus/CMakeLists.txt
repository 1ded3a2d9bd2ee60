# Tests that need a kernel CAN stack (label canbus, besides unit/integration):
# on a kernel without CAN they skip saying so, and tests/vm/can-tests.sh runs
# them for real in a VM.
chassis_test(socketcan_test SOURCES socketcan_test.cpp LIBS chassis::can chassis::core LABELS "unit;canbus")
# Multi-process, on vcan0 with fixed node ids: only one may run at a time,
# so they are not in the unit or integration runs; can-tests.sh runs them.
chassis_test(can_closed_loop_test SOURCES can_closed_loop_test.cpp LIBS chassis::can chassis::service chassis::test_support
             LABELS canbus)
add_dependencies(can_closed_loop_test sim can_gateway distributor fuzzy_pid)
