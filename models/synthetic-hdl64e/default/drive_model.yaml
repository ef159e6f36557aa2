# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.
correlation: [0.379996, 0.102322, 0.183498]
floor_deg: [0.882403, 0.589326, 0.419681]
prior: [0.400583, 0.377277, 0.379719]
fitted_on: "real logs nuscenes-scene-0523, kitti-raw-straight, kitti-raw-stopping (scripts/fit_real_floor.py)"
