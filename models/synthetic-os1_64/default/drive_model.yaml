# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.
correlation: [0.461898, 0.431296, 0.339289]
floor_deg: [0.865628, 0.579264, 0.375491]
prior: [0.400583, 0.377277, 0.379719]
fitted_on: "real logs nuscenes-scene-0523, kitti-raw-straight, kitti-raw-stopping (scripts/fit_real_floor.py)"
