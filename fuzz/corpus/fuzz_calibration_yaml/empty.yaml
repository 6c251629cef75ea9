angle_unit: gon
boresight_rpy: [0, 0, 200]
interior: []
strips: []
