# bridge: every topic to Foxglove over its WebSocket protocol, and the status
# page, on one port (services/bridge/README.md).
#
#   Foxglove: Open connection -> Foxglove WebSocket -> ws://<this computer>:8765
#   status page: http://<this computer>:8765/
address: 127.0.0.1          # 0.0.0.0 to let a laptop or tablet on the vehicle network in
port: 8765
max_clients: 8

# OperatorInput from one client at a time, under the planner's rules
# (deadman, timeout, e-stop, reset). Off unless a deployment turns it on.
client_publish: false
publish_rate_hz: 100
vehicle: ../vehicles/table1.yaml   # its ranges bound a client's OperatorInput at the door (unset: no velocity limit there)

# Flow control, per client (README: "Flow control").
client_budget_kib: 1024     # all its queues together
send_window_ms: 100         # sent and not yet acknowledged by the client: what it takes in this long ...
send_window_kib: 16         # ... but at least this much (what a slow link holds, and can go stale in)
socket_send_buffer_kib: 64  # the kernel's send buffer for it
queue_depth: {safety: 16, events: 64, commands: 256, state: 1024, bulk: 16}
max_age_ms: {safety: 0, events: 0, commands: 250, state: 250, bulk: 0}   # 0: kept however long it waits
# priorities: {"my/fast_topic": state}   # before the built-in table

# tls: {certificate: /etc/chassis/bridge.crt, private_key: /etc/chassis/bridge.key}
