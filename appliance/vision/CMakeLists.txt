set(bodybooth_vision_sources
    segmentation.cpp plate_kernel.cpp light_drift.cpp silhouette.cpp chain_code.cpp corners.cpp skeleton.cpp
    joints.cpp legs.cpp overlay.cpp tracking.cpp)
# The plate segmentation kernel by hand for AVX2 and AVX-512, each file built for its
# instruction set and picked at run time (plate_kernel.cpp); elsewhere the portable loop.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  list(APPEND bodybooth_vision_sources plate_kernel_avx2.cpp plate_kernel_avx512.cpp)
  set_source_files_properties(plate_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-O3;-mavx2;-mfma")
  set_source_files_properties(plate_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-O3;-mavx512f;-mavx512bw;-mavx512vl;-mavx512vbmi;-mfma")
endif()
bodybooth_library(bodybooth_vision
  SOURCES ${bodybooth_vision_sources}
  DEPS bodybooth::opencv bodybooth_geometry bodybooth_log)
# The portable per-pixel loops are written for the auto-vectoriser: no errno from sqrt, and
# float compares that may be if-converted.
set_source_files_properties(segmentation.cpp plate_kernel.cpp PROPERTIES COMPILE_OPTIONS
  "-O3;-fno-math-errno;-fno-trapping-math")
