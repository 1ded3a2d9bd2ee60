# can_gateway: MotorCommands -> the four drives on CAN -> WheelState
# (services/can_gateway/README.md has every parameter).
vehicle: ../vehicles/table1.yaml   # its wheel limit bounds what MotorCommands may ask (docs/safety.md)
bus: socketcan:can0
bitrate_bps: 500000          # as configured on the interface (ip link set can0 type can bitrate 500000)
max_bus_load_pct: 70         # refuse a configuration that would load the bus more

drives: ../drives/chassis_cia402.yaml   # node ids, wheels, gearboxes, the drive profile

rate_hz: 100                 # RPDO refresh and WheelState rate (fuzzy_pid's rate)
sync_period_ms: 10           # SYNC for the drives' synchronous TPDOs; 0 = none
command_timeout_ms: 100      # MotorCommands older than this: zero and quick stop
rearm_speed_radps: 0.05      # after any stop, drives move again only after a command this small
latch_at_start: true         # started or restarted: the drives follow nothing until an operator reset
