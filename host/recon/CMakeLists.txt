bodybooth_library(bodybooth_recon SOURCES bspline.cpp DEPS Eigen3::Eigen)
