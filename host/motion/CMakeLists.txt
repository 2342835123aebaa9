bodybooth_library(bodybooth_motion SOURCES arm_chain.cpp DEPS bodybooth_geometry)
# Tracking runs the appliance's vision library on the host's video (thesis §7.2).
bodybooth_library(bodybooth_track
  SOURCES track.cpp frame_source.cpp
  DEPS bodybooth_pipeline bodybooth_vision bodybooth_image bodybooth_scan bodybooth::opencv
       opencv_videoio
       nlohmann_json::nlohmann_json)
bodybooth_library(bodybooth_animate
  SOURCES animate.cpp animate_scan.cpp
  DEPS bodybooth_host_pipeline bodybooth_track bodybooth_export bodybooth_recon)
