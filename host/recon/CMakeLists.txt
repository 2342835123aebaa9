bodybooth_library(bodybooth_recon
  SOURCES bspline.cpp cross_section.cpp slices.cpp body.cpp measure.cpp
  DEPS bodybooth_camera bodybooth_geometry bodybooth::opencv Eigen3::Eigen
       nlohmann_json::nlohmann_json)
