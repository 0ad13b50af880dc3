description: >-
  The Reference FMUs as fmpy.ssp can run them: Integer, Boolean and Enumeration bindings
  (a Boolean bound false, which fmpy.ssp's own reading of the SSD would set true) and Real,
  Integer and Boolean connections; no String connector, which fmpy.ssp cannot read.
algorithm: {coupling: jacobi}
stop_time: 3.0
instances:
  stair: {fmu: Stair.fmu, step: 0.1}
  decay: {fmu: Dahlquist.fmu, step: 0.1, parameters: {k: 0.5}}
  a:
    fmu: Feedthrough.fmu
    step: 0.1
    parameters: {Float64_fixed_parameter: 1.5}
    start: {Boolean_input: false, Enumeration_input: "Option 2"}
  b:
    fmu: Feedthrough.fmu
    step: 0.1
    start: {Int32_input: -7}
connections:
  - stair.counter -> a.Int32_input
  - decay.x -> a.Float64_continuous_input
  - a.Float64_continuous_output -> b.Float64_continuous_input
  - a.Boolean_output -> b.Boolean_input
record:
  signals: [stair.counter, decay.x, a.Int32_output, a.Float64_continuous_output, a.Boolean_output,
            a.Enumeration_output, b.Int32_output, b.Float64_continuous_output, b.Boolean_output]
