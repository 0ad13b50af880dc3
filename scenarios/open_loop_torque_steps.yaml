description: open-loop torque steps on the outer axis, level base, inner axis free
include: systems/standard.yaml
stop_time: 2.0
instances:
  environment: {parameters: {preset: zero}}
  plant: {parameters: {gyro_arw: 0.0}}
events:
  # torque commands driven by events (no controller yet): +60 N m, -60 N m, off
  - {time: 0.2, instance: actuators, variable: torque_cmd_outer, action: override, value: 60.0}
  - {time: 0.7, instance: actuators, variable: torque_cmd_outer, action: override, value: -60.0}
  - {time: 1.2, instance: actuators, variable: torque_cmd_outer, action: reset}
record:
  interval: 0.001
  signals: [plant.eta, plant.eps, plant.eta_dot, plant.eps_dot, plant.gyro_outer, plant.kinetic_energy,
            actuators.torque_cmd_outer, actuators.motor_torque_outer, actuators.current_outer,
            actuators.friction_outer, actuators.tau_outer, actuators.friction_inner]
expect:
  metrics:
    # Impulse over 0.2..0.7 s with M11 = 24.45 kg m^2 (docs/MODEL.md, constant to 0.2 % over
    # this eps range): no friction gives 60 * 0.5 / 24.45 = 1.227 rad/s; the full Coulomb level
    # of bearing + motor (18.1 + 2.71 N m) all the time gives (60 - 20.81) * 0.5 / 24.45 = 0.801.
    - {metric: peak, signal: plant.eta_dot, t_to: 0.7, min: 0.801, max: 1.227}
    # Current loop in torque mode: i = T / Km = 60 / 5.11 = 11.742 A while the command holds.
    - {metric: peak, signal: actuators.current_outer, t_from: 0.3, t_to: 0.7, min: 11.73, max: 11.75}
    # Motor torque = Km i (1 +- 4 % ripple): between 60 and 62.4 N m.
    - {metric: peak, signal: actuators.motor_torque_outer, t_from: 0.3, t_to: 0.7, min: 60.0, max: 62.41}
    # Dahl friction never exceeds its Coulomb level (18.1 + 2.71 N m outer, 2.7 + 0.54 inner).
    - {metric: peak, signal: actuators.friction_outer, max: 20.81}
    - {metric: peak, signal: actuators.friction_inner, max: 3.240000001}
    # Before 0.2 s no torque acts on the outer axis (gravity has no moment about a vertical axis),
    # but the free, top-heavy inner gimbal starts to fall and its angular acceleration reacts on
    # the outer through M12 = 0.364 kg m^2: |M12 dd_eps| <= 0.364 (2.63 + 0.14 + 3.24) / 2.9
    # = 0.75 N m against the outer Dahl stiffness (80 + 12 N m/rad), at most 0.0081 rad quasi
    # statically, twice that with dynamic overshoot.
    - {metric: peak, signal: plant.eta, t_to: 0.2, max: 0.016}
  reference:
    file: references/open_loop_torque_steps.csv
    signals: [plant.eta, plant.eps, plant.eta_dot, actuators.tau_outer]
    time_tol: 0.001
    value_tol: 1.0e-6
    rel_tol: 1.0e-6
plots:
  - {title: "Outer axis: angle and rates", signals: [plant.eta, plant.eta_dot, plant.gyro_outer], file: outer.png}
  - {title: "Outer axis: torques", signals: [actuators.torque_cmd_outer, actuators.motor_torque_outer,
                                             actuators.friction_outer, actuators.tau_outer], file: torques.png}
  - {title: "Inner axis (free, top-heavy in this frame reading)", signals: [plant.eps, plant.eps_dot], file: inner.png}
