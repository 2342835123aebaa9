bodybooth_library(bodybooth_booth
  SOURCES hardware.cpp session.cpp fakes.cpp
  DEPS bodybooth_pipeline bodybooth_vision bodybooth_scan bodybooth_image bodybooth_seal
       bodybooth_uplink bodybooth::opencv)
