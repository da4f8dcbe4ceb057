# The paper's stage 1 (Moura et al., Tables 3-7): which stability and control derivatives
# of the linear 747 make PIO more or less likely, per pilot model.
#
# Every derivative of Table 2 is varied on its own from -1x to 3x its nominal value
# (17 values: the sign change, zero and the nominal 1x are among them) with the others at
# nominal. "onset" scenarios fly each pilot at its PIO onset gain on the original model
# (found first by bisection, see `onset:`): a value whose ROVER level exceeds the
# original's is high proneness (Tables 3-5, Table 6 their intersection). "severe"
# scenarios fly at twice that gain: a value whose level is below the original's lowers
# proneness (Table 7). `harness report` builds the tables and figures.
name: paper_stage1
seed: 7
duration_s: 60
plant: {kind: linear}
aircraft: {model: b747-etkin}
controller: {kind: lqr}
record: none
max_runs: 2000
onset: {threshold_pct: 0.0, gain_min: 0.1, gain_max: 100.0, rel_tol: 0.01}
scenarios:
  - name: tustin onset
    pilot: {model: tustin, gain_onset_factor: 1.0}
  - name: crossover onset
    pilot: {model: crossover, gain_onset_factor: 1.0}
  - name: precision onset
    pilot: {model: precision, gain_onset_factor: 1.0}
  - name: tustin severe
    pilot: {model: tustin, gain_onset_factor: 2.0}
  - name: crossover severe
    pilot: {model: crossover, gain_onset_factor: 2.0}
  - name: precision severe
    pilot: {model: precision, gain_onset_factor: 2.0}
sweep:
  mode: each
  axes:
    aircraft.derivatives.*: {relative: [-1.0, 3.0, 17]}
# What docs/stage1.md claims, kept as scenario checks (`pytest campaigns/paper_stage1.yaml`).
expect:
  - name: every stage-1 run flies
    check: all(status == "ok")
  - name: halving Cmq raises the PIO level at onset, for each pilot
    where: pilot.gain_onset_factor == 1.0
    by: pilot.model
    check: >-
      mean(pio_level_pct, where=aircraft.derivatives.Cmq == -11.96)
      > mean(pio_level_pct, where=aircraft.derivatives.Cmq == -23.92) + 5
  - name: reversing Czde raises the PIO level at onset, for each pilot
    where: pilot.gain_onset_factor == 1.0
    by: pilot.model
    check: >-
      mean(pio_level_pct, where=aircraft.derivatives.Czde == 0.3648)
      > mean(pio_level_pct, where=aircraft.derivatives.Czde == -0.3648)
  - name: Cxu never raises the PIO level at onset
    where: pilot.gain_onset_factor == 1.0
    by: pilot.model
    check: >-
      max(pio_level_pct, where=aircraft.derivatives.Cxu < 1)
      <= mean(pio_level_pct, where=aircraft.derivatives.Cxu == -0.108) + 0.1
  - name: twice the onset gain is severe PIO on the original model
    where: pilot.gain_onset_factor == 2.0 and aircraft.derivatives.Cmq == -23.92
    check: all(pio_level_pct > 50)
