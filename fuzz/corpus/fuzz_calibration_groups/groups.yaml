set: "9"
boresight: fixed
principal_point: {mode: prior, sigma: [0.005, 0.004]}
strip_gnss_drift: free
time_offset: {mode: prior, sigma: 0.001}
use_imu: false
