crs: EPSG:32632
angle_unit: gon
gnss_imu: gnss.csv
ground_points: gcp.csv
image_measurements: meas.csv
check_points: [P2]
cameras:
  - id: 1
    camera_constant_mm: 100.0
    principal_point_mm: [0, 0]
    distortion: {k1: 0.0, k2: 0.0, p1: 0.0}
    pixel_pitch_mm: 0.01
    image_size_px: [1000, 800]
mounting: {preset: aerial}
stochastic_model:
  gnss_sigma_m: [0.05, 0.05, 0.1]
  image_sigma_um: 2
