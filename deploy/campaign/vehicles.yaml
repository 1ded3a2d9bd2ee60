# The ranges chassis-campaign draws a randomised vehicle from (tools/campaign/README.md;
# the models: libs/plant/README.md, "Disturbances"). Each is [lo, hi], drawn uniformly
# and independently, per wheel or per drive where the model has four; a seed gives the
# same vehicle on every machine. Beside each range: where it comes from — a figure of
# this project's, a class of data sheet, or, where neither exists, an assumption said
# as such. The nominal vehicle (deploy/sim/sim.yaml) lies inside every range.

payload:
  # Up to half the platform's own 2000 kg: a loaded pallet on a 2 t carrier. Empty is
  # as likely as full.
  mass_kg: [0, 1000]
  # Where its centre lands on the 2.06 x 1.68 m deck: within 0.4 m of the middle
  # lengthwise and 0.3 m across (assumed placing by forklift; the wheels' support
  # polygon is 1.03 x 0.84 m half-widths, so every draw keeps all four wheels loaded).
  cog_x_m: [-0.4, 0.4]
  cog_y_m: [-0.3, 0.3]
  # Yaw inertia per kg about its own centre: a 1.2 x 1.0 m pallet footprint,
  # (1.2^2 + 1.0^2) / 12 = 0.203 m^2 (a uniform box).
  yaw_inertia_m2_per_kg: 0.203

# True rolling radius / the vehicle file's 0.225 m: polyurethane rollers wear and are
# moulded to about +-2 mm (assumed; no data for these wheels): +-1 %.
wheel_radius_scale: [0.99, 1.01]

roller_ripple:
  # Rollers per wheel (an integer): Mecanum wheels of 400-500 mm carry 8 to 12.
  rollers: [8, 12]
  # Dip of the rolling radius where the contact passes between rollers, fraction of
  # R: 0.2-1.1 mm (assumed: the roller profile's envelope error).
  amplitude: [0.001, 0.005]

drives:
  # Speed-loop gain: an induction motor's slip gain moves with its rotor temperature
  # (copper: +40 % resistance over 100 K), and each Curtis is trimmed by hand
  # (assumed +-20 % between drives).
  gain_scale: [0.8, 1.2]
  # Torque behind the speed loop's request: the current loop of a drive with 100-300 Hz
  # torque bandwidth, 0.5-1.6 ms, and PWM/sampling delay on top (assumed up to 3 ms).
  torque_lag_ms: [0.5, 3.0]
  # Available torque: battery sag under load and thermal derating (assumed, up to -10 %).
  torque_limit_scale: [0.9, 1.0]

torque_ripple:
  # The 6th harmonic of an inverter-fed induction motor's electrical frequency: a few
  # per cent of the torque (assumed 0-3 %), 6 per electrical revolution = 12 per
  # motor revolution for 2 pole pairs.
  amplitude: [0.0, 0.03]
  per_rev: 12

ground:
  # Polyurethane on dry concrete or asphalt. The shipped 0.8 (deploy/sim/sim.yaml) in the
  # middle; tyre-road tables give 0.6-1.0 on dry surfaces.
  friction_coefficient: [0.6, 0.9]
  # Rolling resistance coefficient: the shipped 0.02 in the middle, a factor 1.5 each way.
  rolling_resistance: [0.013, 0.03]
  # Traction per load per unit slip ratio of a roller: the shipped 10 is an assumption
  # (sim.yaml: the order of a tyre's 10-20); no figure for Mecanum rollers is known to
  # us, so a factor two each way.
  slip_stiffness: [5, 20]
  # Drainage fall of industrial floors and yards: up to 2 %, falling towards a heading
  # drawn uniformly in [0, 360) deg.
  grade_pct: [0, 2]

imu:
  rate_hz: 100
  # White rate noise: MEMS gyro data sheets give ~0.004 deg/s/sqrt(Hz) (navigation
  # grade) to ~0.015 (consumer grade).
  noise_density_dps_per_rthz: [0.004, 0.015]
  # Turn-on bias of an uncalibrated MEMS gyro: within +-1 deg/s.
  bias_dps: [-1.0, 1.0]
  # In-run bias wander (rate random walk) and a temperature drift: 1e-4 deg/s per s is
  # a 0.01 deg/s/K tempco on a 1 K per 100 s warm-up (assumed).
  bias_random_walk_dps_per_rts: [0.0001, 0.0005]
  bias_drift_dps_per_s: [-0.0001, 0.0001]
  # Scale-factor error: +-0.5 %.
  scale_error: [-0.005, 0.005]
