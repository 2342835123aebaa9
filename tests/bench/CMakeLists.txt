add_executable(vision_bench vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE bodybooth_pipeline bodybooth_sys benchmark::benchmark opencv_video
                                           bodybooth_warnings)
target_compile_definitions(vision_bench PRIVATE
  BODYBOOTH_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/tests/data/booth-s1")

add_executable(track_bench track_bench.cpp)
target_link_libraries(track_bench PRIVATE bodybooth_vision bodybooth_sys benchmark::benchmark
                                          bodybooth_warnings)
target_compile_definitions(track_bench PRIVATE
  BODYBOOTH_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/tests/data/booth-s1")

if(BODYBOOTH_BUILD_HOST)
  add_executable(recon_bench recon_bench.cpp)
  target_link_libraries(recon_bench PRIVATE bodybooth_host_pipeline bodybooth_pipeline bodybooth_calib
                                            bodybooth_sys benchmark::benchmark bodybooth_warnings)
  target_compile_definitions(recon_bench PRIVATE
    BODYBOOTH_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/tests/data/booth-s1")
endif()

if(BODYBOOTH_BUILD_HOST)
  add_executable(link_bench link_bench.cpp)
  target_link_libraries(link_bench PRIVATE bodybooth_server bodybooth_uplink bodybooth_pipeline
                                           bodybooth_calib bodybooth_sys benchmark::benchmark
                                           bodybooth_warnings)
  target_compile_definitions(link_bench PRIVATE
    BODYBOOTH_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/tests/data/booth-s1"
    BODYBOOTH_CERTS_SCRIPT="${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs"
    BODYBOOTHD="$<TARGET_FILE:bodyboothd>")
  add_dependencies(link_bench bodyboothd)
endif()

if(BODYBOOTH_BUILD_HOST)
  add_executable(console_bench console_bench.cpp)
  target_link_libraries(console_bench PRIVATE bodybooth_web benchmark::benchmark bodybooth_warnings)
  target_compile_definitions(console_bench PRIVATE
    BODYBOOTH_CERTS_SCRIPT="${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs")
endif()
