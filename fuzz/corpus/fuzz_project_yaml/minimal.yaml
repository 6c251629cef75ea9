crs: EPSG:32632
gnss_imu: gnss.csv
cameras:
  - id: 1
    camera_constant_mm: 100.0
    pixel_pitch_mm: 0.01
    image_size_px: [1000, 800]
