# Quick start: the three pilot models fly the original linear 747 (stage 1 loop:
# pilot -> LQR pitch servo -> actuator -> Etkin & Reid 747) through the default
# sequence of pitch holds, each at a moderate and at a high gain. `make demo` runs it.
name: quickstart
seed: 1
duration_s: 60
plant: {kind: linear}
aircraft: {model: b747-etkin}
controller: {kind: lqr}          # LQR servo with the defaults of harness/lqr.py
record: pio                      # recordings of runs with PIO (and of failed runs)
scenarios:
  - name: tustin low
    pilot: {model: tustin, gain: 1.0}
  - name: tustin high
    pilot: {model: tustin, gain: 4.0}
  - name: crossover low
    pilot: {model: crossover, gain: 4.0}
  - name: crossover high
    pilot: {model: crossover, gain: 15.0}
  - name: precision low
    pilot: {model: precision, gain: 2.0}
  - name: precision high
    pilot: {model: precision, gain: 8.0}
