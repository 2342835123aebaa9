bodybooth_library(bodybooth_host_pipeline
  SOURCES reconstruct_scan.cpp
  DEPS bodybooth_export bodybooth_recon bodybooth_scan bodybooth_camera)
