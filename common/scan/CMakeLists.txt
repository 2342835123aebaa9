bodybooth_library(bodybooth_scan
  SOURCES manifest.cpp scan_dir.cpp
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json bodybooth::opencv bodybooth_image)
