# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.
correlation: [0.310828, 0.432595, 0.395445]
floor_deg: [0.893731, 0.584077, 0.428009]
prior: [0.400583, 0.377277, 0.379719]
fitted_on: "real logs nuscenes-scene-0523, kitti-raw-straight, kitti-raw-stopping (scripts/fit_real_floor.py)"
