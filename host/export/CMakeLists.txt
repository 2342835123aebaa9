bodybooth_library(bodybooth_export
  SOURCES mesh.cpp vrml.cpp preview.cpp
  DEPS bodybooth_recon bodybooth_camera bodybooth::opencv Eigen3::Eigen)
