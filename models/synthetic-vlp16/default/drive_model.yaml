# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.
correlation: [0.411173, 0.148831, 0.182373]
floor_deg: [0.859472, 0.583234, 0.383107]
prior: [0.400583, 0.377277, 0.379719]
fitted_on: "real logs nuscenes-scene-0523, kitti-raw-straight, kitti-raw-stopping (scripts/fit_real_floor.py)"
