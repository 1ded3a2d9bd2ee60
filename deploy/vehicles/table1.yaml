# The paper's chassis (Table 1 of Chen Wenke et al., CSAM 2013): a 2000 kg
# platform on four 45-degree Mecanum wheels, each an AC motor behind a Curtis
# 1236 controller.
name: csam2013-table1

geometry:
  wheelbase_m: 2.060        # L
  track_m: 1.680            # W
  wheel_radius_m: 0.225     # R
  roller_angle_deg: 45      # alpha

inertia:
  mass_kg: 2000             # m
  yaw_inertia_kgm2: 2020    # Iz
  wheel_inertia_kgm2: 1.619 # Iw (wheel, plus motor and gearbox reflected to it)

limits:
  # 14 rad/s at the wheel = 3.15 m/s straight ahead: above the paper's
  # fastest test (2 m/s, §3.4) with margin for rotation on top of it.
  max_wheel_speed_radps: 14.0
  # The largest wheel acceleration any part of the chain may ask for (a
  # WheelTargets feed-forward beyond it is refused): 50 rad/s^2 is 11 m/s^2
  # at the rim, beyond what the rollers can pass to the ground (mu g = 7.8
  # m/s^2 at mu 0.8), so no honest request comes near it. With the
  # kinematics it bounds body accelerations at 11.3 m/s^2 and 6.0 rad/s^2.
  max_wheel_accel_radps2: 50.0
  # A measured wheel speed beyond this is a sensor fault (default: twice
  # max_wheel_speed_radps): a wheel spinning free on ice may pass the command
  # limit, not by a factor of two.
  max_measured_wheel_speed_radps: 28.0
