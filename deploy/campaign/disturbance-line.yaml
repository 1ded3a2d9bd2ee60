# The disturbance scenario of the campaign (campaign.yaml, docs/campaign.md):
# the §3.3 line at 1 m/s (path line_1p0: 30 m along +x from the start, the
# heading held) with, on top of each randomised vehicle's own deviations,
#   - an icy patch under the left wheels' track, 1.5 m long: shorter than the
#     2.06 m wheelbase, so that it is under one wheel at a time (front left,
#     then rear left). Ice: mu 0.1 (tyre-road tables give 0.05-0.2 on ice);
#   - a payload step while driving: 500 kg put on 0.3 m ahead of and 0.2 m left
#     of the centre at 20 s (a pallet dropped by a forklift), 100 kg m^2 about
#     its own centre (a 1.2 x 1.0 m pallet).
# The vehicle starts at rest at the origin facing +x; its left wheels run at
# y = +0.84 m. Applied after the vehicle's section (plant::read_disturbances).
payload_step: {at_s: 20, mass_kg: 500, cog_m: [0.3, 0.2], yaw_inertia_kgm2: 100}
ground:
  patches:
    - {name: ice under the left wheels, x_m: [8.0, 9.5], y_m: [0.45, 1.3], friction_coefficient: 0.1}
