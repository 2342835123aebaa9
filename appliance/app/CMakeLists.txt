add_executable(bodybooth-appliance main.cpp)
target_link_libraries(bodybooth-appliance PRIVATE bodybooth_pipeline bodybooth_sys CLI11::CLI11 bodybooth_warnings)
target_compile_definitions(bodybooth-appliance PRIVATE BODYBOOTH_VERSION="${PROJECT_VERSION}")
install(TARGETS bodybooth-appliance RUNTIME DESTINATION bin COMPONENT appliance)

add_executable(bodyboothd bodyboothd.cpp)
target_link_libraries(bodyboothd PRIVATE bodybooth_daemon bodybooth_sys CLI11::CLI11
                                         PkgConfig::SYSTEMD bodybooth_warnings)
target_compile_definitions(bodyboothd PRIVATE BODYBOOTH_VERSION="${PROJECT_VERSION}")
install(TARGETS bodyboothd RUNTIME DESTINATION sbin COMPONENT appliance)
