bodybooth_library(bodybooth_store
  SOURCES store.cpp
  DEPS bodybooth_wire bodybooth_scan bodybooth_log SQLite::SQLite3)
bodybooth_library(bodybooth_server
  SOURCES config.cpp server.cpp control.cpp tracking_log.cpp
  DEPS bodybooth_store bodybooth_web bodybooth_link bodybooth_wire bodybooth_config
       bodybooth_host_pipeline bodybooth_vision bodybooth_camera bodybooth_log bodybooth_seal)
target_compile_definitions(bodybooth_server PRIVATE BODYBOOTH_VERSION="${PROJECT_VERSION}")
