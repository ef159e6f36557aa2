# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.
correlation: [0.8725869570925933, 0.7446017278078441, 0.17216765576710977]
floor_deg: [0, 0, 0]
prior: [0.3125, 0.3625, 0.3375]
fitted_on: "val"
