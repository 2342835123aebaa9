# The host side: calibration and epipolar geometry (calib), reconstruction (recon). Export,
# motion, the server and the CLI land here next; see DESIGN.md.
add_subdirectory(calib)
add_subdirectory(recon)
add_subdirectory(app)
