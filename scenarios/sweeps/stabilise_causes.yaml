description: "isolating runs for the designed stabilisation (docs/STABILISATION.md): what each of its parts takes off the rough sea's LOS jitter"
# The designed controller on stabilise_designed.yaml's run, each of its parts taken away in turn,
# and the thesis's rate loops (mode rate) beside it with the causes the issue names removed: the
# gravity (plant.g = 0 for the thesis's loops; the designed mode feeds it forward instead), the
# deck roll across a raised line of sight that the outer gyro cannot see (the boresight level,
# eps0 = 0, for the thesis's loops; the cross-elevation gyro for the designed mode), and the
# designed controller at the thesis's bandwidth.
scenario: ../stabilise_designed.yaml
list:
  - {controller.mode: rate}
  - {controller.mode: rate, plant.g: 0.0}
  - {controller.mode: rate, plant.g: 0.0, plant.eps0: 0.0}
  - {controller.los_sensor: outer_gyro, controller.feedforward: none}
  - {controller.feedforward: none}
  - {controller.feedforward: gravity}
  - {controller.feedforward: base_motion}
  - {controller.feedforward: full}
  - {controller.los_sensor: outer_gyro, controller.feedforward: full}
  # the designed sensing and feedforward at the thesis's bandwidth: its rate-loop gains (Kp/Ki
  # 300/150 outer, 750/50 inner: crossovers 2 and 41 Hz) in place of the design's, no roll-off
  - {controller.Kp_stab_outer: 300.0, controller.Ki_stab_outer: 150.0, controller.Kp_stab_inner: 750.0,
     controller.Ki_stab_inner: 50.0, controller.rolloff_hz_outer: 0.0, controller.rolloff_hz_inner: 0.0}
