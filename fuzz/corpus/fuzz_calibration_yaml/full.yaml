# aat system calibration (docs/project-file.md, "Calibration YAML")
angle_unit: deg
# boresight misalignment (droll, dpitch, dyaw) about the body axes
boresight_rpy: [0.0573, -0.1146, 145.6]
gnss_shift_m: [0.1, -0.2, 0.3]
lever_arm_correction_m: [0.01, 0.02, -0.03]
time_offset_s: 0.0015
interior:
  - camera: 1
    dc_mm: 0.012
    dx0_mm: -0.003
    dy0_mm: 0.004
    dk1: 1e-05
    dk2: -2e-07
    dk3: 3e-09
    dp1: 1e-06
    dp2: -2e-06
strips:
  - strip: 3
    t0_s: 1234.5
    gnss_shift_m: [1, 2, 3]
    gnss_drift_m_per_s: [0.001, 0.002, 0.003]
    attitude_shift: [0.0057, 0.0115, 0.0172]
    attitude_drift_per_s: [5.7e-06, 1.1e-05, 1.7e-05]
precision:
  parameters: ["boresight_roll", "gnss_shift_z", "dc"]
  sigma: [1e-05, 0.02, 0.004]
  correlation:
    - [1, 0.2, -0.97]
    - [0.2, 1, 0.1]
    - [-0.97, 0.1, 1]
