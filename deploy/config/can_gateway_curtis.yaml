# can_gateway for Curtis 1236 controllers with the paper's VCL speed-mode
# program: no SYNC (the controllers send on their own timers), 250 kbit/s.
vehicle: ../vehicles/table1.yaml   # its wheel limit bounds what MotorCommands may ask (docs/safety.md)
bus: socketcan:can0
bitrate_bps: 250000
max_bus_load_pct: 70

drives: ../drives/chassis_curtis.yaml

rate_hz: 100
sync_period_ms: 0
command_timeout_ms: 100
rearm_speed_radps: 0.05
latch_at_start: true         # started or restarted: the drives follow nothing until an operator reset
