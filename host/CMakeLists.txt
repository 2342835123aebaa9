# The host side: calibration and epipolar geometry (calib), reconstruction (recon), arm
# kinematics (motion), the CLI (app). Export, tracking and the server land here next; see
# DESIGN.md.
add_subdirectory(calib)
add_subdirectory(recon)
add_subdirectory(motion)
add_subdirectory(app)
