# How the stage-1 tables move with ROVER's thresholds (DESIGN 3.8). The three pilots at
# their onset gain, as in campaigns/paper_stage1.yaml, with the pitch-rate amplitude
# threshold at 8, 12 (default) or 16 deg/s peak-to-peak, or the phase threshold at 160,
# 180 (default) or 200 deg, one threshold changed at a time. Each scenario's onset gain
# is searched again with its own thresholds (the paper's procedure applied consistently),
# so a table moves both because the detector changes and because the gain does.
# Every derivative goes from -1x to 3x nominal in 7 steps (0x is not among them).
# 5 settings x 3 pilots x 13 derivatives x 7 values = 1365 runs. `harness report OUT`
# builds the tables per scenario and the pilot-independent ones per setting (group).
name: stage1_thresholds
seed: 7
duration_s: 60
plant: {kind: linear}
aircraft: {model: b747-etkin}
controller: {kind: lqr}
record: none
max_runs: 1500
onset: {threshold_pct: 0.0, gain_min: 0.1, gain_max: 100.0, rel_tol: 0.01}
scenarios:
  - {name: tustin onset q12 ph180, pilot: {model: tustin, gain_onset_factor: 1.0}}
  - {name: crossover onset q12 ph180, pilot: {model: crossover, gain_onset_factor: 1.0}}
  - {name: precision onset q12 ph180, pilot: {model: precision, gain_onset_factor: 1.0}}
  - {name: tustin onset q8 ph180, pilot: {model: tustin, gain_onset_factor: 1.0}, rover: {q_amp_deg_s: 8}}
  - {name: crossover onset q8 ph180, pilot: {model: crossover, gain_onset_factor: 1.0}, rover: {q_amp_deg_s: 8}}
  - {name: precision onset q8 ph180, pilot: {model: precision, gain_onset_factor: 1.0}, rover: {q_amp_deg_s: 8}}
  - {name: tustin onset q16 ph180, pilot: {model: tustin, gain_onset_factor: 1.0}, rover: {q_amp_deg_s: 16}}
  - {name: crossover onset q16 ph180, pilot: {model: crossover, gain_onset_factor: 1.0}, rover: {q_amp_deg_s: 16}}
  - {name: precision onset q16 ph180, pilot: {model: precision, gain_onset_factor: 1.0}, rover: {q_amp_deg_s: 16}}
  - {name: tustin onset q12 ph160, pilot: {model: tustin, gain_onset_factor: 1.0}, rover: {phase_min_deg: 160}}
  - {name: crossover onset q12 ph160, pilot: {model: crossover, gain_onset_factor: 1.0}, rover: {phase_min_deg: 160}}
  - {name: precision onset q12 ph160, pilot: {model: precision, gain_onset_factor: 1.0}, rover: {phase_min_deg: 160}}
  - {name: tustin onset q12 ph200, pilot: {model: tustin, gain_onset_factor: 1.0}, rover: {phase_min_deg: 200}}
  - {name: crossover onset q12 ph200, pilot: {model: crossover, gain_onset_factor: 1.0}, rover: {phase_min_deg: 200}}
  - {name: precision onset q12 ph200, pilot: {model: precision, gain_onset_factor: 1.0}, rover: {phase_min_deg: 200}}
sweep:
  mode: each
  axes:
    aircraft.derivatives.*: {relative: [-1.0, 3.0, 7]}
