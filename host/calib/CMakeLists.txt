bodybooth_library(bodybooth_calib SOURCES epipolar.cpp DEPS Eigen3::Eigen)
