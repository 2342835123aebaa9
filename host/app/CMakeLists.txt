add_executable(bodybooth-host main.cpp)
target_link_libraries(bodybooth-host PRIVATE bodybooth_calib bodybooth_host_pipeline bodybooth_track bodybooth_animate bodybooth_server bodybooth_scan bodybooth_sys
                                             PkgConfig::SYSTEMD
                                             CLI11::CLI11 bodybooth_warnings)
target_compile_definitions(bodybooth-host PRIVATE BODYBOOTH_VERSION="${PROJECT_VERSION}")
install(TARGETS bodybooth-host RUNTIME DESTINATION bin COMPONENT host)
