# Quick start: the three pilot models fly the original linear 747 (stage 1 loop:
# pilot -> LQR pitch servo -> actuator -> Etkin & Reid 747) through the default
# sequence of pitch holds. `make demo` runs this file.
name: quickstart
seed: 1
duration_s: 60
plant: {kind: linear}
aircraft: {model: b747-etkin}
controller: {kind: lqr, Q: [1.0e-4, 1.0e-4, 1.0, 10.0, 5.0], R: 10.0, k_stick_deg: 10.0}
record: all
scenarios:
  - name: tustin
    pilot: {model: tustin, gain: 6.0}
  - name: crossover
    pilot: {model: crossover, gain: 6.0}
  - name: precision
    pilot: {model: precision, gain: 6.0}
