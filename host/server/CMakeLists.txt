bodybooth_library(bodybooth_server
  SOURCES store.cpp config.cpp server.cpp control.cpp tracking_log.cpp
  DEPS bodybooth_link bodybooth_wire bodybooth_config bodybooth_host_pipeline bodybooth_vision bodybooth_camera
       bodybooth_log bodybooth_seal SQLite::SQLite3)
target_compile_definitions(bodybooth_server PRIVATE BODYBOOTH_VERSION="${PROJECT_VERSION}")
