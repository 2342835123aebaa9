bodybooth_library(bodybooth_daemon
  SOURCES config.cpp lines.cpp parameters.cpp tracking.cpp tuning.cpp
  DEPS bodybooth_booth bodybooth_camera_libcamera bodybooth_gpio bodybooth_uplink bodybooth_log bodybooth_config
       bodybooth_sys bodybooth_screen)
