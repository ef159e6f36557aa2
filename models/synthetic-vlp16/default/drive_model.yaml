# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.
correlation: [0.483992, 0.415614, 0.338956]
floor_deg: [0.860756, 0.581313, 0.367519]
prior: [0.400583, 0.377277, 0.379719]
fitted_on: "real logs nuscenes-scene-0523, kitti-raw-straight, kitti-raw-stopping (scripts/fit_real_floor.py)"
