description: >-
  The Modelica Reference FMUs with a connection of every FMI 2.0 type libcosim carries
  (Real, Integer, Boolean, String), a binding of every type and typed events. Feedthrough
  copies each input to its output; Stair counts up by one every second; Dahlquist decays
  (forward Euler, 0.1 s). Its Enumeration variables are neither connected, bound nor recorded.
algorithm: {coupling: jacobi}
stop_time: 3.0
instances:
  stair: {fmu: Stair.fmu, step: 0.1}
  decay: {fmu: Dahlquist.fmu, step: 0.1, parameters: {k: 0.5}}
  a:
    fmu: Feedthrough.fmu
    step: 0.1
    parameters: {Float64_fixed_parameter: 1.5, Float64_tunable_parameter: -2.25}
    start: {Float64_discrete_input: 0.125, Boolean_input: true, String_input: "FMI is awesome!"}
  b:
    fmu: Feedthrough.fmu
    step: 0.1
    start: {Int32_input: -7}
connections:
  - stair.counter -> a.Int32_input
  - decay.x -> a.Float64_continuous_input
  - a.Float64_continuous_output -> b.Float64_continuous_input
  - a.Float64_discrete_output -> b.Float64_discrete_input
  - a.Boolean_output -> b.Boolean_input
  - a.String_output -> b.String_input
events:
  - {time: 0.5, instance: a, variable: Boolean_input, action: override, value: false}
  - {time: 1.0, instance: a, variable: String_input, action: override, value: "second, with a comma"}
  - {time: 1.5, instance: a, variable: Boolean_input, action: reset}
  - {time: 2.0, instance: a, variable: Float64_discrete_input, action: override, value: 4.5}
  - {time: 2.5, instance: b, variable: Int32_input, action: override, value: 11}
record:
  signals: [stair.counter, decay.x,
            a.Float64_continuous_input, a.Float64_continuous_output, a.Float64_discrete_input,
            a.Float64_discrete_output, a.Int32_input, a.Int32_output, a.Boolean_input, a.Boolean_output,
            a.String_input, a.String_output,
            b.Float64_continuous_input, b.Float64_continuous_output, b.Float64_discrete_input,
            b.Float64_discrete_output, b.Int32_input, b.Int32_output, b.Boolean_input, b.Boolean_output,
            b.String_input, b.String_output]
