description: a row of the thesis's error-integral tables (3.14, 3.15), outer axis, under platform motion
# The base of `gimbal-cosim report thesis` (orchestrator/gimbal_cosim/thesis/report.py,
# error_overrides): each row sets the step (the event's value), the controller mode, the
# pre-filter, the sea state and the integrals' window (stop_time, t_to) as overrides.
# Position error = step command - encoder angle; rate error = 0 - gyro rate.
include: ../systems/closed_loop.yaml
stop_time: 3.0
instances:
  environment: {parameters: {preset: rough}}
  controller: {parameters: {mode: global_lqi, prefilter_hz_outer: 1.0}}
events:
  - {time: 0.0, instance: controller, variable: eta_ref, action: override, value: 0.5}
record:
  signals: [plant.eta, plant.gyro_outer, controller.eta_ref]
expect:
  metrics:
    # tabulated beside the thesis's figures, not judged: the bounds hold anything finite
    - {metric: ise, signal: plant.eta, minus: controller.eta_ref, t_to: 3.0, max: 1.0e9}
    - {metric: iae, signal: plant.eta, minus: controller.eta_ref, t_to: 3.0, max: 1.0e9}
    - {metric: itae, signal: plant.eta, minus: controller.eta_ref, t_to: 3.0, max: 1.0e9}
    - {metric: ise, signal: plant.gyro_outer, t_to: 3.0, max: 1.0e9}
    - {metric: iae, signal: plant.gyro_outer, t_to: 3.0, max: 1.0e9}
    - {metric: itae, signal: plant.gyro_outer, t_to: 3.0, max: 1.0e9}
