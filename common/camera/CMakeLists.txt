bodybooth_library(bodybooth_camera
  SOURCES camera.cpp
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json bodybooth_sys)
