# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.
correlation: [0.8415520126272219, 0.7943502852296174, 0.5136977750316615]
floor_deg: [0, 0, 0]
prior: [0.3125, 0.3625, 0.3375]
fitted_on: "val"
