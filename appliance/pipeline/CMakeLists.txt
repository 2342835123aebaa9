bodybooth_library(bodybooth_pipeline
  SOURCES process_capture.cpp
  DEPS bodybooth_vision bodybooth_image bodybooth_scan bodybooth_log)
