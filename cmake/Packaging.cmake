# Debian packages (CPack): bodybooth-appliance (the daemon, the CLI, the systemd unit, the
# commented default configuration, a system user in the gpio and video groups) and
# bodybooth-host (the CLI, bodybooth-certs, the server's unit and configuration, a system
# user and its data directory). Library dependencies come from dpkg-shlibdeps.
#   cmake --preset release && cmake --build --preset release && (cd build/release && cpack)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/bodyboothd.service
              ${PROJECT_SOURCE_DIR}/systemd/bodybooth-screen.service
        DESTINATION lib/systemd/system COMPONENT appliance)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/bodyboothd.yaml
        DESTINATION /etc/bodybooth COMPONENT appliance)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION share/doc/bodybooth COMPONENT appliance)
# The README links its pages as docs/…: they keep that place beside it.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs DESTINATION share/doc/bodybooth COMPONENT appliance)
if(BODYBOOTH_BUILD_HOST)
  install(FILES ${PROJECT_SOURCE_DIR}/systemd/bodybooth-host.service
          DESTINATION lib/systemd/system COMPONENT host)
  install(FILES ${PROJECT_SOURCE_DIR}/systemd/host.yaml DESTINATION /etc/bodybooth COMPONENT host)
  install(PROGRAMS ${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs DESTINATION bin COMPONENT host)
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_VENDOR "bodybooth")
set(CPACK_PACKAGE_CONTACT "bodybooth maintainers <bodybooth@localhost>")
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
if(CMAKE_CROSSCOMPILING)
  # dpkg-shlibdeps reads the build machine's dpkg database: name the board's libraries.
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS OFF)
  # tests/packages/run installs them in an arm64 root and runs the programs: a missing one
  # fails there.
  set(bodybooth_common_libs "libopencv-core406, libopencv-imgproc406, libopencv-imgcodecs406, libjpeg62-turbo, libyaml-cpp0.7, libsystemd0, libprotobuf32, libssl3, libstdc++6, libgcc-s1, libc6, ")
  set(bodybooth_board_libs "${bodybooth_common_libs}libgpiod2, libcamera0.0.3, ")
  set(bodybooth_host_libs "${bodybooth_common_libs}libopencv-calib3d406, libopencv-stitching406, libopencv-videoio406, libsqlite3-0, ")
else()
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(bodybooth_board_libs "")
  set(bodybooth_host_libs "")
endif()
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_APPLIANCE_PACKAGE_NAME bodybooth-appliance)
set(CPACK_COMPONENT_APPLIANCE_DESCRIPTION
    "bodybooth booth appliance: the daemon that scans a person on a button press")
# procps: /bin/kill for the unit's ExecReload.
set(CPACK_DEBIAN_APPLIANCE_PACKAGE_DEPENDS "${bodybooth_board_libs}adduser, procps, systemd")
set(CPACK_DEBIAN_APPLIANCE_PACKAGE_CONTROL_EXTRA
    "${PROJECT_SOURCE_DIR}/cmake/packaging/appliance/conffiles;${PROJECT_SOURCE_DIR}/cmake/packaging/appliance/postinst;${PROJECT_SOURCE_DIR}/cmake/packaging/appliance/prerm;${PROJECT_SOURCE_DIR}/cmake/packaging/appliance/postrm")
set(CPACK_DEBIAN_HOST_PACKAGE_NAME bodybooth-host)
set(CPACK_DEBIAN_HOST_PACKAGE_DEPENDS "${bodybooth_host_libs}adduser, openssl, systemd")
set(CPACK_DEBIAN_HOST_PACKAGE_CONTROL_EXTRA
    "${PROJECT_SOURCE_DIR}/cmake/packaging/host/conffiles;${PROJECT_SOURCE_DIR}/cmake/packaging/host/postinst;${PROJECT_SOURCE_DIR}/cmake/packaging/host/prerm;${PROJECT_SOURCE_DIR}/cmake/packaging/host/postrm")
set(CPACK_COMPONENT_HOST_DESCRIPTION
    "bodybooth host: calibration, reconstruction, measurement, tracking and animation")
if(BODYBOOTH_BUILD_HOST)
  set(CPACK_COMPONENTS_ALL appliance host)
else()
  set(CPACK_COMPONENTS_ALL appliance)
endif()
include(CPack)
