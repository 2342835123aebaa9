bodybooth_library(bodybooth_calib
  SOURCES epipolar.cpp cube.cpp marks.cpp calibrate.cpp
  DEPS Eigen3::Eigen bodybooth::opencv bodybooth_image opencv_calib3d nlohmann_json::nlohmann_json)
