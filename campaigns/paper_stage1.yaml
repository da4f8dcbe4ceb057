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
