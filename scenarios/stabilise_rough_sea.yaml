description: stabilisation on a rough sea; the rate loops hold zero inertial rate (rate mode)
# The first purpose of the thesis's platform: keep the line of sight still in inertial space
# while the deck rolls, pitches and yaws (our rough preset: 79-93 % of the Table 2.6 bounds).
# The controller's rate mode closes only the two rate PI loops (thesis gains) on the gyros,
# with zero rate references; gyro noise on (seeded), Dahl friction, 1 kHz.
include: systems/closed_loop.yaml
stop_time: 20.0
instances:
  environment: {parameters: {preset: rough}}
  controller: {parameters: {mode: rate}}
  plant: {parameters: {eps0: 0.2}}   # looking 11.5 deg up, at the sky
record:
  interval: 0.002
  signals: [plant.eta, plant.eps, plant.gyro_outer, plant.gyro_inner, plant.los_x, plant.los_y, plant.los_z,
            controller.torque_cmd_outer, controller.torque_cmd_inner, environment.roll, environment.pitch]
derived:
  # LOS motion resolved into the image's two axes, from its direction at t = 0, in microradians
  - {name: los_right, function: deviation_right, args: {a: [plant.los_x, plant.los_y, plant.los_z]}, scale: 1.0e6, unit: urad}
  - {name: los_up, function: deviation_up, args: {a: [plant.los_x, plant.los_y, plant.los_z]}, scale: 1.0e6, unit: urad}
expect:
  metrics:
    # Outer axis: the static unbalance under deck motion is the disturbance (docs/MODEL.md:
    # -90.4 N m per sin(roll), +280 N m per sin(pitch)). Rough sea's first components (0.18 rad
    # at 10 s, 0.027 rad at 6 s) give 16.3 and 7.6 N m; the rate PI (Kp 300 N m s/rad, Ki 150
    # N m/rad) on J = 24.5 kg m^2 passes w/|J (jw)^2 + Kp jw + Ki| = 2.67e-3 and 3.1e-3
    # rad/s per N m: 0.043 and 0.024 rad/s amplitude, 0.035 rad/s RMS without friction.
    # Friction only damps (takes energy out), so that linear estimate is the ceiling (+15 %
    # for the smaller components); gravity must show: at least half of it.
    - {metric: stab_rms, signal: plant.gyro_outer, t_from: 2.0, min: 0.0175, max: 0.040}
    # Inner axis: static torques of at most 3.9 N m (gravity at eps = 0.2 rad) + 3.24 N m
    # (friction) against Kp 750 N m s/rad leave at most 9.5e-3 rad/s.
    - {metric: stab_rms, signal: plant.gyro_inner, t_from: 2.0, max: 0.0095}
    # ... and the same bound on the up drift, which that decaying rate error produces; the
    # top-heavy inner gimbal (docs/MODEL.md) tilted up is pulled further up: positive.
    - {metric: drift, signal: derived.los_up, t_from: 2.0, min: 0.0, max: 9500.0}
    # The oscillating part of that rate at the sea's frequencies (w >= 0.628 rad/s) moves the
    # angle by at most 9.5e-3 / 0.628 = 15 mrad RMS; a peak is at most 3 RMS (crest factor of
    # a few summed sinusoids).
    - {metric: jitter_rms, signal: derived.los_up, t_from: 2.0, max: 15000.0}
    - {metric: jitter_peak, signal: derived.los_up, t_from: 2.0, max: 45000.0}
    # Right: the outer residual (<= 0.040 rad/s RMS, as above) plus the deck roll the outer gyro
    # cannot see, roll rate x sin(eps) (0.161 rad/s x sin 0.2 / sqrt 2 = 0.023 rad/s RMS), both
    # at 0.1 Hz or faster (w >= 0.628 rad/s): angle RMS <= (0.040 + 0.023) / 0.628 = 0.1 rad.
    - {metric: jitter_rms, signal: derived.los_right, t_from: 2.0, max: 1.0e5}
    - {metric: jitter_peak, signal: derived.los_right, t_from: 2.0, max: 3.0e5}
    # No static torque acts across the line of sight, so the right drift is only the slope the
    # least-squares line finds in that oscillation: at most 12 A / (w T^2) for amplitude
    # A = 0.14 rad (sqrt 2 x 0.1), w = 0.628 rad/s over T = 18 s: 8.3 mrad/s.
    - {metric: drift, signal: derived.los_right, t_from: 2.0, min: -8300.0, max: 8300.0}
plots:
  - {title: "LOS deviation from its initial direction", signals: [derived.los_right, derived.los_up], file: los.png}
  - {title: "inertial rates (gyros)", signals: [plant.gyro_outer, plant.gyro_inner], file: gyro.png}
  - {title: "deck motion", signals: [environment.roll, environment.pitch], file: deck.png}
