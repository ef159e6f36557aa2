# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.
correlation: [0.890751884534157, 0.7574700711271429, 0.3282059715865728]
floor_deg: [0, 0, 0]
prior: [0.3125, 0.3625, 0.3375]
fitted_on: "val"
