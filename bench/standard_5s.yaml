# Benchmark scenario of bench/bench_master.py and tests/test_libcosim.py: the
# standard system (rough sea) for 5 s with torque commands overriding the
# actuators' unconnected command inputs (no controller yet), so both axes
# move: the outer axis spins up and is reversed at 2.5 s, the inner axis
# rises onto its upper end stop (80 deg) at about 1.1 s and is pushed back.
include: ../scenarios/systems/standard.yaml
description: standard system, rough sea, torque command steps (bench)
stop_time: 5.0
events:
  - {time: 0.2, instance: actuators, variable: torque_cmd_outer, action: override, value: 60.0}
  - {time: 0.2, instance: actuators, variable: torque_cmd_inner, action: override, value: 8.0}
  - {time: 2.5, instance: actuators, variable: torque_cmd_outer, action: override, value: -60.0}
  - {time: 2.5, instance: actuators, variable: torque_cmd_inner, action: override, value: -8.0}
record:
  signals: [plant.eta, plant.eps]
