# The pythonfmu blocks (the readable Python reference) in place of the native ones:
# a scenario includes this file after the system it builds on, e.g.
#   include: [pi_step_outer_0p5.yaml, systems/pythonfmu.yaml]
# The results are the same bit for bit (tests/test_scenarios.py runs every
# scenario both ways); the run takes longer (docs/NATIVE.md, the costs).
instances:
  environment: {fmu: ../../fmus/Environment.fmu}
  actuators: {fmu: ../../fmus/Actuators.fmu}
  plant: {fmu: ../../fmus/GimbalPlant.fmu}
