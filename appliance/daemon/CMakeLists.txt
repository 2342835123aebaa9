bodybooth_library(bodybooth_daemon
  SOURCES config.cpp lines.cpp
  DEPS bodybooth_booth bodybooth_log bodybooth_config)
