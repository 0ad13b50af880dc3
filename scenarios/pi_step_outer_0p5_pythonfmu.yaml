# pi_step_outer_0p5.yaml on the pythonfmu blocks (environment, actuators, plant: the
# readable Python reference) instead of the native ones of the standard system. The
# expectations and the reference trace are inherited; the trace is met bit for bit.
include: [pi_step_outer_0p5.yaml, systems/pythonfmu.yaml]
