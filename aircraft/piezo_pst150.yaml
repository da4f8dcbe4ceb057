# Piezo stage of our own, after Shen et al. (PSt 150/7/100 actuator, capacitive sensor).
# SI units (V, m, s). The "true" plant is richer than the controller's model on purpose:
# 40 play operators with an exponential threshold density and a mild concave bow,
# position-dependent time constant and an unmodelled fast pole pair, so that
# inverse compensation with a 10-operator identified model cannot be perfect.
amplifier:
  v_min_volt: -30.0          # PSt 150 allows -30 V .. +150 V
  v_max_volt: 150.0
hysteresis:
  n_operators: 40            # true plant; the controller identifies its own (fewer)
  r_max_volt: 75.0           # thresholds r_i = i * r_max / n, i = 0..n-1
  linear_weight_fraction: 0.3  # w_0 share of the total weight
  decay_volt: 20.0           # w_i ∝ exp(-r_i / decay) for i >= 1
  stroke_m: 100.0e-6         # output at v_max on the first loading curve
  bow: 0.04                  # y = h (1 - bow h / stroke) / (1 - bow): concave, not PI
dynamics:
  t_min_s: 1.0e-3            # time constant at y = 0 ...
  t_max_s: 3.5e-3            # ... growing linearly to this at y = stroke (paper: 1-3.5 ms)
  t_nominal_s: 2.0e-3        # the controller's nominal T
  fast_omega_rad_s: 6886.0   # unmodelled pole pair -5930 ± 3500j rad/s (our reading of
  fast_zeta: 0.861           #   the paper's illegible "-593 ± 35"); omega 0 turns it off
disturbance:
  bias_m: 0.5e-6             # input disturbance d, in output units (adds to v)
  amp_m: 0.3e-6
  freq_hz: 7.0
sensor:
  noise_std_m: 3.0e-9        # capacitive gap sensor, white
  lsb_m: 2.29e-9             # 16-bit A/D over 150 µm
identification:
  duration_s: 8.0            # quasi-static decaying triangle loop, 0.25 Hz
  freq_hz: 0.25
