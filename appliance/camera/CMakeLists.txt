bodybooth_library(bodybooth_camera_libcamera
  SOURCES libcamera_cameras.cpp
  DEPS bodybooth_booth bodybooth_log bodybooth::opencv PkgConfig::LIBCAMERA)
