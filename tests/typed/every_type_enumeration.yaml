description: >-
  every_type.yaml with its Enumeration variables used too: a bound by item name, the
  connection a.Enumeration_output -> b.Enumeration_input, an event and both recorded.
  libcosim 0.11 ignores FMI 2.0 Enumeration variables, so only our master runs it.
include: every_type.yaml
instances:
  a: {start: {Enumeration_input: "Option 2"}}
connections:
  - a.Enumeration_output -> b.Enumeration_input
events:
  - {time: 1.2, instance: a, variable: Enumeration_input, action: override, value: 1}
record:
  signals: [stair.counter, a.Int32_output, a.Enumeration_input, a.Enumeration_output, b.Enumeration_input,
            b.Enumeration_output, b.String_output]
