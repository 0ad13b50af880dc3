description: outer cascade PI, 1.0 rad position step with the 1 Hz pre-filter (thesis Tables 3.8, 3.9)
# The thesis's chosen outer gains give 1.8 % / 1.1 s: Table 3.10's row for 1.0 rad with the
# 1 Hz pre-filter, the step assumed for Tables 3.8-3.9. Conditions as position_step_inner.yaml;
# the rate loop at the thesis's gains (300, 150).
include: ../../systems/closed_loop.yaml
stop_time: 5.0
instances:
  environment: {parameters: {preset: zero}}
  controller: {parameters: {mode: cascade_pi, prefilter_hz_outer: 1.0}}
events:
  - {time: 0.0, instance: controller, variable: eta_ref, action: override, value: 1.0}
record:
  signals: [plant.eta, controller.eta_ref_filtered, actuators.motor_torque_outer]
expect:
  metrics:
    - {metric: overshoot, signal: plant.eta, r: 1.0, y0: 0.0, max: 10.0}
    - {metric: settling_time, signal: plant.eta, r: 1.0, y0: 0.0, band: 0.02, max: 2.0}
    - {metric: steady_state_error, signal: plant.eta, r: 1.0, min: -0.01, max: 0.01}
    - {metric: peak, signal: actuators.motor_torque_outer, max: 203.0}
