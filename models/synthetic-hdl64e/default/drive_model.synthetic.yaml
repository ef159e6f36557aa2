# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.
correlation: [0.8977846371652831, 0.7722718159858225, 0.5128234645033259]
floor_deg: [0, 0, 0]
prior: [0.3125, 0.3625, 0.3375]
fitted_on: "val"
