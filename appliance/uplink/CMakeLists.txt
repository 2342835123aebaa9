bodybooth_library(bodybooth_uplink
  SOURCES uplink.cpp
  DEPS bodybooth_link bodybooth_wire bodybooth_scan bodybooth_log)
target_compile_definitions(bodybooth_uplink PRIVATE BODYBOOTH_VERSION="${PROJECT_VERSION}")
