bodybooth_library(bodybooth_gpio
  SOURCES gpiod_lines.cpp
  DEPS bodybooth_booth bodybooth_log PkgConfig::GPIOD)
