crs: EPSG:32632
angle_unit: gon
origin: [48.0, 9.0, 0.0]
gnss_imu: gnss.csv
ground_points: gcp.csv
image_measurements: meas.csv
cameras:
  - id: 1
    name: test
    camera_constant_mm: 100.0
    principal_point_mm: [0.01, -0.02]
    pixel_pitch_mm: 0.01
    image_size_px: [1000, 800]
lever_arm:
  offset_m: [0.1, 0.2, -0.3]
  frame: camera
stochastic_model:
  image_sigma_um: 3
  imu_sigma_mgon: [1, 2, 3]
