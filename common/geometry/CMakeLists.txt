bodybooth_library(bodybooth_geometry
  SOURCES lines.cpp rotation.cpp
  DEPS Eigen3::Eigen)
