set: auto
gnss_shift: free
lever_arm: {mode: prior, sigma: [0.01, 0.01, 0.02]}
rolling_shutter: free
use_gnss: true
