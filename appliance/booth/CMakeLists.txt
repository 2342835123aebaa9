bodybooth_library(bodybooth_booth
  SOURCES hardware.cpp session.cpp fakes.cpp
  DEPS bodybooth_pipeline bodybooth_scan bodybooth::opencv)
