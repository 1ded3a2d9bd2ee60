# can_gateway on the virtual bus vcan0, in front of the simulated drives
# (deploy/sim_can.yaml). As can_gateway.yaml otherwise.
vehicle: ../vehicles/table1.yaml   # its wheel limit bounds what MotorCommands may ask (docs/safety.md)
bus: socketcan:vcan0
bitrate_bps: 500000          # vcan has no bitrate; the load estimate assumes the real bus's
max_bus_load_pct: 70
drives: ../drives/chassis_cia402.yaml
rate_hz: 100
sync_period_ms: 10
command_timeout_ms: 300
rearm_speed_radps: 0.05
priority: 40                 # SCHED_FIFO for the I/O thread (refused without the right: it says so and runs on)
# Simulated drives on an emulated machine (the VM tests run everything under
# software emulation) stall for 100 ms at times; every supervision timeout
# gets four times its margin here. On a vehicle: 1 (the default).
timeout_scale: 4
latch_at_start: true         # started or restarted: the drives follow nothing until an operator reset
