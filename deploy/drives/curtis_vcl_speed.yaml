# A Curtis 1234/1236/1238 AC motor controller running a VCL program in speed
# mode, with the PDO map of a public Curtis integration
# (docs/architecture.md §8). Everything here is what the VCL program
# defines, not a CANopen device profile: check it against your program's
# Setup_Mailbox calls (COB-IDs, byte order, scaling) before driving a vehicle.
name: curtis-vcl-speed
kind: vcl
byte_order: little

startup:
  # A Curtis controller is not reset over NMT here: the gateway waits for its
  # heartbeat, starts it (NMT start) and waits for its telemetry.
  reset_node: false
  boot_timeout_ms: 5000
  sdo_timeout_ms: 500
  enable_timeout_ms: 1000

heartbeat:
  period_ms: 100              # the controller's own heartbeat rate (a Curtis parameter)
  configure: false
  timeout_ms: 350

# The controller's PDO timeout: it faults with 72 PDO_TIMEOUT when the
# throttle frames stop for this long (its own watchdog).
drive_watchdog_ms: 200
# Speed mode: throttle 100 % asks for this motor speed (the controller's
# Max Speed parameter; 4100 rpm as in deploy/sim/drive_curtis1236.yaml).
full_scale_rpm: 4100
standstill_rpm: 10

# This profile assumes the VCL program reports its fault code in the first
# manufacturer-specific byte of an EMCY (error code 0xFF00, device specific),
# and an EMCY with error code 0 when the fault clears.
fault_code: {source: emcy_vendor, offset: 0, type: uint8}
fault_names:
  - {code: 72, name: PDO_TIMEOUT}
  - {code: 55, name: COMPUTER_TIMEOUT}

rpdo:
  - name: throttle
    cob_id: 0x200 + node
    dlc: 4
    fields:
      - {signal: throttle, type: int16, offset: 0, unit: "%", min: -100, max: 100}
      - {name: reset_code, type: uint16, offset: 2, value: 0x4850}

tpdo:
  - name: currents
    cob_id: 0x180 + node
    dlc: 7
    transmission: event
    period_ms: 20
    fields:
      - {signal: current, name: rms_current, type: int16, offset: 0, unit: A, scale: 0.1, min: 0, max: 1000}
      - {name: battery_current, type: int16, offset: 2, unit: A, scale: 0.1, min: -1000, max: 1000}
      - {name: keyswitch_voltage, type: uint16, offset: 4, unit: V, scale: 0.01, min: 0, max: 150}
      - {name: battery_soc, type: uint8, offset: 6, unit: "%", min: 0, max: 100}
  - name: speeds
    cob_id: 0x280 + node
    dlc: 8
    transmission: event
    period_ms: 10
    fields:
      - {signal: actual_velocity, name: motor_rpm, type: int16, offset: 0, unit: rpm, min: -8000, max: 8000}
      - {name: vehicle_speed, type: int16, offset: 2, unit: km/h, scale: 0.1}
      - {signal: temperature, name: controller_temperature, type: int16, offset: 4, unit: degC, scale: 0.1, min: -40, max: 150}
      - {signal: motor_temperature, type: int16, offset: 6, unit: degC, scale: 0.1, min: -40, max: 200}
