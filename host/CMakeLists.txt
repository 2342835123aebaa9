# The host side: calibration and epipolar geometry (calib), slice reconstruction and
# measurements (recon), meshes, VRML and previews (export), one scan end to end (pipeline),
# arm kinematics and tracking (motion), the scan store and the booths' server (server), the
# operator's web console (web), the CLI (app); see DESIGN.md.
add_subdirectory(calib)
add_subdirectory(recon)
add_subdirectory(export)
add_subdirectory(pipeline)
add_subdirectory(motion)
add_subdirectory(web)
add_subdirectory(server)
add_subdirectory(app)
