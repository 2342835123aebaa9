bodybooth_library(bodybooth_vision
  SOURCES segmentation.cpp silhouette.cpp chain_code.cpp corners.cpp skeleton.cpp joints.cpp
          overlay.cpp tracking.cpp
  DEPS bodybooth::opencv bodybooth_geometry bodybooth_log)
# The per-pixel kernels are written for the auto-vectoriser: no errno from sqrt, and float
# compares that may be if-converted.
set_source_files_properties(segmentation.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
