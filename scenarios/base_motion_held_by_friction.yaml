description: calm sea, no torque; the outer axis is held by its friction, the inner rests on its stop
include: systems/standard.yaml
stop_time: 20.0
instances:
  environment: {parameters: {preset: calm}}
  plant: {parameters: {eps0: 1.3962634015954636}}   # at the upper stop (80 deg)
record:
  interval: 0.01
  signals: [plant.eta, plant.eps, plant.eta_dot, plant.gyro_outer, plant.gyro_inner, plant.stop_torque,
            actuators.friction_outer, actuators.friction_inner,
            environment.roll, environment.pitch, environment.yaw_rate]
plots:
  - {title: "Base motion", signals: [environment.roll, environment.pitch], file: base.png}
  - {title: "Gimbal relative angles", signals: [plant.eta, plant.eps], file: angles.png}
  - {title: "Friction torques", signals: [actuators.friction_outer, actuators.friction_inner, plant.stop_torque], file: friction.png}
expect:
  metrics:
    # Held: the outer friction stays below 90 % of its Coulomb level (18.1 + 2.71 N m). The
    # static disturbance about the outer axis is at most g (|c_x| roll + |c_y| pitch) = 10.2 N m
    # with the first mass moments c_x = -9.66, c_y = 28.5 kg m at eps = 80 deg and the calm
    # sea's amplitude sums (0.072, 0.012 rad); the Dahl pre-sliding spring (92 N m/rad on
    # 24.5 kg m^2, 0.31 Hz) amplifies the pitch components.
    - {metric: peak, signal: actuators.friction_outer, max: 18.73}
    # Dahl deflection from rest at 90 % of the Coulomb level: (Tc/sigma0) ln(1/(1 - 0.9)) = 0.52 rad.
    - {metric: peak, signal: plant.eta, max: 0.52}
    # The inner rests on its stop: gravity at 80 deg, -m g (r_x cos 80 + r_z sin 80) = 7.00 N m,
    # held by the stop; the calm sea moves it by at most |dG/d eps| 0.012 rad = 0.02 N m and
    # (1 - cos 0.072) = 0.3 %; the inner friction adds < 0.05 N m (the axis hardly moves).
    - {metric: peak, signal: plant.stop_torque, t_from: 1.0, min: 6.94, max: 7.03}
    # ...and never leaves it: static penetration s k d = 7 N m gives d = 0.31 mrad.
    - {metric: peak, signal: plant.eps, t_from: 1.0, min: 1.3962634, max: 1.3972634}
