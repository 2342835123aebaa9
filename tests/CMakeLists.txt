include(GoogleTest)

# bodybooth_test(NAME SOURCES... DEPS...): one GoogleTest binary per library.
function(bodybooth_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main GTest::gmock
                                        bodybooth_warnings)
  target_compile_definitions(${name} PRIVATE
    BODYBOOTH_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/tests/data/booth-s1"
    BODYBOOTH_SECOND_PERSON_DIR="${PROJECT_SOURCE_DIR}/tests/data/booth-s5")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# The synthetic booth the end-to-end tests render themselves.
add_library(bodybooth_synth STATIC support/synthetic_booth.cpp)
target_include_directories(bodybooth_synth PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bodybooth_synth PUBLIC Eigen3::Eigen bodybooth::opencv
                                      PRIVATE bodybooth_warnings)
# Ray casting a few million rays per scan: optimised even in Debug builds.
target_compile_options(bodybooth_synth PRIVATE -O2)
target_compile_definitions(bodybooth_synth PRIVATE EIGEN_NO_DEBUG)

bodybooth_test(common_geometry_test SOURCES common/geometry_test.cpp DEPS bodybooth_geometry)
bodybooth_test(common_scan_test SOURCES common/manifest_test.cpp common/scan_dir_test.cpp
               DEPS bodybooth_scan)
bodybooth_test(common_camera_test SOURCES common/camera_test.cpp
               DEPS bodybooth_camera bodybooth::opencv opencv_calib3d)
bodybooth_test(common_log_test SOURCES common/log_test.cpp DEPS bodybooth_log)
bodybooth_test(common_wire_test SOURCES common/wire_test.cpp DEPS bodybooth_wire)
bodybooth_test(common_image_test SOURCES common/chroma_test.cpp common/image_file_test.cpp
               DEPS bodybooth_image)
bodybooth_test(appliance_vision_test
  SOURCES appliance/vision/segmentation_test.cpp appliance/vision/silhouette_test.cpp
          appliance/vision/chain_code_test.cpp appliance/vision/corners_test.cpp
          appliance/vision/skeleton_test.cpp appliance/vision/joints_test.cpp
          appliance/vision/tracking_test.cpp appliance/vision/light_drift_test.cpp
          appliance/vision/legs_test.cpp
  DEPS bodybooth_vision bodybooth_synth)
bodybooth_test(appliance_pipeline_test
  SOURCES appliance/pipeline/sample_booth_test.cpp appliance/pipeline/bad_input_test.cpp
          appliance/pipeline/imaging_test.cpp appliance/pipeline/second_person_test.cpp
          appliance/pipeline/pose_check_test.cpp appliance/pipeline/population_test.cpp
          appliance/pipeline/synthetic_booth_test.cpp
  DEPS bodybooth_pipeline bodybooth_synth)

bodybooth_test(appliance_booth_test SOURCES appliance/booth/session_test.cpp
               DEPS bodybooth_booth)
target_compile_definitions(appliance_booth_test PRIVATE
  BODYBOOTH_CERTS_SCRIPT="${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs")
bodybooth_test(common_seal_test SOURCES common/seal_test.cpp DEPS bodybooth_seal)
target_compile_definitions(common_seal_test PRIVATE
  BODYBOOTH_CERTS_SCRIPT="${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs")
bodybooth_test(appliance_screen_test SOURCES appliance/screen/screen_test.cpp
               DEPS bodybooth_screen)
bodybooth_test(appliance_daemon_test
               SOURCES appliance/daemon/config_test.cpp appliance/daemon/tracking_test.cpp
                       appliance/daemon/prompter_test.cpp appliance/daemon/tuning_test.cpp
               DEPS bodybooth_daemon nlohmann_json::nlohmann_json)
target_compile_definitions(appliance_daemon_test PRIVATE
  BODYBOOTH_SYSTEMD_DIR="${PROJECT_SOURCE_DIR}/systemd"
  BODYBOOTH_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/tests/data/booth-s1")

# The command-line contract, run as a user would. Commands name their targets, so that a
# cross build runs them through its emulator.
add_test(NAME cli.appliance_process_sample
         COMMAND bodybooth-appliance process
                 --capture ${PROJECT_SOURCE_DIR}/tests/data/booth-s1
                 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-scan-s1)
set_tests_properties(cli.appliance_process_sample PROPERTIES FIXTURES_SETUP sample_scan)
add_test(NAME cli.appliance_help COMMAND bodybooth-appliance --help)
add_test(NAME cli.appliance_missing_capture
         COMMAND bodybooth-appliance process --capture /nonexistent --out ${CMAKE_CURRENT_BINARY_DIR}/x)
set_tests_properties(cli.appliance_missing_capture PROPERTIES WILL_FAIL TRUE)

# The real hardware backends against simulated hardware: run inside the HIL VM by
# tests/hil/run, not by CTest (the devices exist only there).
add_executable(appliance_hil_test hil/hil_test.cpp)
target_link_libraries(appliance_hil_test PRIVATE bodybooth_gpio bodybooth_camera_libcamera
                                                 GTest::gtest_main bodybooth_warnings)

# The portable plate kernel (what arm64 and x86-64 CPUs without AVX2 run) is fast only if
# GCC vectorises it: the build's own compiler is asked, so a cross build checks the arm64
# loop. Sanitizer builds instrument the loop and are left out.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT BODYBOOTH_SANITIZERS)
  add_test(NAME build.segmentation_kernel_vectorises
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/kernel_vectorises.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR}/appliance/vision/plate_kernel.cpp classifyRowPortable)
endif()

# Scripted tests start the programs themselves: on the build machine only.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME cli.bodyboothd_sample
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/bodyboothd_sample.sh $<TARGET_FILE:bodyboothd>
                   ${PROJECT_SOURCE_DIR}/tests/data/booth-s1 ${CMAKE_CURRENT_BINARY_DIR}/cli-bodyboothd
                   ${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs)
  add_test(NAME cli.systemd_verify_bodyboothd
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/systemd_verify.sh
                   ${PROJECT_SOURCE_DIR}/systemd/bodyboothd.service $<TARGET_FILE:bodyboothd>
                   ${CMAKE_CURRENT_BINARY_DIR}/cli-systemd)
  add_test(NAME cli.systemd_verify_screen
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/systemd_verify.sh
                   ${PROJECT_SOURCE_DIR}/systemd/bodybooth-screen.service $<TARGET_FILE:bodyboothd>
                   ${CMAKE_CURRENT_BINARY_DIR}/cli-systemd-screen)
endif()

# The host's libraries, programs and their tests (-DBODYBOOTH_BUILD_HOST=OFF leaves them out).
if(BODYBOOTH_BUILD_HOST)
  # The host's unit tests and scripted tests run on the build machine; a cross build (the
  # host for arm64, for its package) runs the command tests below through its emulator.
  if(NOT CMAKE_CROSSCOMPILING)
    # A small VRML97 reader and transform evaluator for checking the exporter's meaning.
    add_library(bodybooth_vrml_scene STATIC support/vrml_scene.cpp)
    target_include_directories(bodybooth_vrml_scene PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(bodybooth_vrml_scene PUBLIC Eigen3::Eigen PRIVATE bodybooth_warnings)

    # A capture processed and its cameras calibrated, as the first two commands do.
    add_library(bodybooth_processed_sample STATIC support/processed_sample.cpp)
    target_include_directories(bodybooth_processed_sample PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(bodybooth_processed_sample PUBLIC bodybooth_pipeline bodybooth_calib
                                                     PRIVATE bodybooth_warnings)

    bodybooth_test(host_calib_test SOURCES host/calib/epipolar_test.cpp host/calib/calibrate_test.cpp
                   DEPS bodybooth_calib)
    bodybooth_test(host_recon_test
      SOURCES host/recon/bspline_test.cpp host/recon/cross_section_test.cpp
              host/recon/slices_test.cpp host/recon/measure_test.cpp
      DEPS bodybooth_recon bodybooth_calib bodybooth_synth bodybooth_camera)
    bodybooth_test(host_pipeline_test
      SOURCES host/pipeline/sample_reconstruct_test.cpp host/pipeline/synthetic_reconstruct_test.cpp
              host/pipeline/whole_body_test.cpp host/pipeline/population_accuracy_test.cpp
              host/pipeline/bad_scan_test.cpp
      DEPS bodybooth_host_pipeline bodybooth_pipeline bodybooth_calib bodybooth_vrml_scene
           bodybooth_synth bodybooth_processed_sample nlohmann_json::nlohmann_json)
    bodybooth_test(host_export_test
      SOURCES host/export/sample_body.cpp host/export/skin_test.cpp host/export/gltf_test.cpp
              host/export/three_test.cpp
      DEPS bodybooth_export bodybooth_host_pipeline bodybooth_processed_sample
           nlohmann_json::nlohmann_json)
    target_compile_definitions(host_export_test PRIVATE BODYBOOTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    bodybooth_test(host_motion_test
      SOURCES host/motion/arm_chain_test.cpp host/motion/track_test.cpp
              host/motion/synthetic_track_test.cpp host/motion/animate_test.cpp
      DEPS bodybooth_motion bodybooth_track bodybooth_animate bodybooth_pipeline bodybooth_synth
           nlohmann_json::nlohmann_json)

    bodybooth_test(host_server_test
      SOURCES host/server/store_test.cpp host/server/link_test.cpp host/server/config_test.cpp
              host/server/tracking_log_test.cpp
      DEPS bodybooth_server bodybooth_uplink bodybooth_pipeline bodybooth_calib)
    target_compile_definitions(host_server_test PRIVATE
      BODYBOOTH_CERTS_SCRIPT="${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs"
      BODYBOOTH_SYSTEMD_DIR="${PROJECT_SOURCE_DIR}/systemd")
    bodybooth_test(host_web_test
      SOURCES host/web/password_test.cpp host/web/console_test.cpp
      DEPS bodybooth_web bodybooth_scan)
    target_compile_definitions(host_web_test PRIVATE
      BODYBOOTH_CERTS_SCRIPT="${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs")
    bodybooth_test(host_store_fault_test
      SOURCES host/server/store_fault_test.cpp
      DEPS bodybooth_server bodybooth_uplink bodybooth_pipeline bodybooth_calib)
    target_compile_definitions(host_store_fault_test PRIVATE
      BODYBOOTH_CERTS_SCRIPT="${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs")

    add_test(NAME cli.booth_end_to_end
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/booth_end_to_end.sh
                     $<TARGET_FILE:bodybooth-host> $<TARGET_FILE:bodyboothd>
                     ${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs
                     ${PROJECT_SOURCE_DIR}/tests/data/booth-s1 ${CMAKE_CURRENT_BINARY_DIR}/cli-e2e)
    set_tests_properties(cli.booth_end_to_end PROPERTIES TIMEOUT 600)
    # The subject's screen in Chromium, following a scripted scan of a real bodyboothd to
    # the model a real host made of it.
    add_test(NAME browser.subject_screen_walks_through_a_scan
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/screen_browser.sh
                     $<TARGET_FILE:bodybooth-host> $<TARGET_FILE:bodyboothd>
                     ${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs
                     ${PROJECT_SOURCE_DIR}/tests/data/booth-s1
                     ${PROJECT_SOURCE_DIR}/appliance/screen/assets
                     ${CMAKE_CURRENT_SOURCE_DIR}/clients ${CMAKE_CURRENT_BINARY_DIR}/browser-screen)
    set_tests_properties(browser.subject_screen_walks_through_a_scan PROPERTIES TIMEOUT 300)
    # The operator's console in Chromium against real serve and bodyboothd processes.
    foreach(part scans tuning)
      set(name browser.console_${part})
      if(part STREQUAL scans)
        set(name browser.console_scans_and_erasure)
      endif()
      add_test(NAME ${name}
               COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/console_browser.sh
                       $<TARGET_FILE:bodybooth-host> $<TARGET_FILE:bodyboothd>
                       ${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs
                       ${PROJECT_SOURCE_DIR}/tests/data/booth-s1 ${PROJECT_BINARY_DIR}/web
                       ${CMAKE_CURRENT_SOURCE_DIR}/clients
                       ${CMAKE_CURRENT_BINARY_DIR}/browser-console-${part} ${part})
      set_tests_properties(${name} PROPERTIES TIMEOUT 400)
    endforeach()
    add_test(NAME cli.link_faults
             COMMAND env STORE_FAULTS=1 WORKERS=1 ${CMAKE_CURRENT_SOURCE_DIR}/cli/link_faults.sh
                     $<TARGET_FILE:bodybooth-host> $<TARGET_FILE:bodyboothd>
                     $<TARGET_FILE:bodybooth-appliance> ${PROJECT_SOURCE_DIR}/host/app/bodybooth-certs
                     ${PROJECT_SOURCE_DIR}/tests/data/booth-s1 ${CMAKE_CURRENT_BINARY_DIR}/cli-faults 45 7)
    set_tests_properties(cli.link_faults PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
    add_test(NAME cli.systemd_verify_host
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/systemd_verify.sh
                     ${PROJECT_SOURCE_DIR}/systemd/bodybooth-host.service
                     $<TARGET_FILE:bodybooth-host> ${CMAKE_CURRENT_BINARY_DIR}/cli-systemd-host)
    add_test(NAME cli.host_reconstruct_batch_with_a_bad_scan
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/reconstruct_batch.sh $<TARGET_FILE:bodybooth-host>
                     ${CMAKE_CURRENT_BINARY_DIR}/cli-scan-s1 ${CMAKE_CURRENT_BINARY_DIR}/cameras-s1.json
                     ${CMAKE_CURRENT_BINARY_DIR}/cli-batch)
    set_tests_properties(cli.host_reconstruct_batch_with_a_bad_scan PROPERTIES
                         FIXTURES_REQUIRED "sample_scan;sample_cameras")
    add_test(NAME cli.debian_packages
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/package_contents.sh ${PROJECT_BINARY_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/cli-packages)
    add_test(NAME cli.host_animate_sample
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/animate_sample.sh $<TARGET_FILE:bodybooth-host>
                     ${CMAKE_CURRENT_BINARY_DIR}/cli-scan-s1 ${CMAKE_CURRENT_BINARY_DIR}/cameras-s1.json
                     ${CMAKE_CURRENT_BINARY_DIR}/cli-track-s1/angles.csv
                     ${PROJECT_SOURCE_DIR}/tests/data/booth-s1/tracking/frames
                     ${CMAKE_CURRENT_BINARY_DIR}/cli-animate-s1)
    # The model's textures come from the sample's reconstruction, finished before it.
    set_tests_properties(cli.host_animate_sample PROPERTIES
                         FIXTURES_REQUIRED "sample_scan;sample_cameras;sample_angles;sample_model"
                         FIXTURES_SETUP sample_animation)
    # Blender's own glTF importer on the sample's model.glb and animation.glb.
    add_test(NAME cli.blender_imports_the_models
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/blender_check.sh
                     ${CMAKE_CURRENT_BINARY_DIR}/cli-scan-s1/model.glb
                     ${CMAKE_CURRENT_BINARY_DIR}/cli-animate-s1/animation.glb
                     ${CMAKE_CURRENT_BINARY_DIR}/cli-blender)
    set_tests_properties(cli.blender_imports_the_models PROPERTIES
                         FIXTURES_REQUIRED "sample_model;sample_animation" TIMEOUT 300)
    # X_ITE, an X3D browser, loads the sample's model.x3d in Chromium without a complaint.
    add_test(NAME cli.x_ite_reads_the_x3d
             COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/clients/x_ite_check.mjs
                     ${CMAKE_CURRENT_BINARY_DIR}/cli-scan-s1/model.x3d 16)
    set_tests_properties(cli.x_ite_reads_the_x3d PROPERTIES FIXTURES_REQUIRED sample_model
                         TIMEOUT 120)
  endif()

  add_test(NAME cli.host_help COMMAND bodybooth-host --help)
  add_test(NAME cli.host_calibrate_sample
           COMMAND bodybooth-host calibrate
                   --cube ${PROJECT_SOURCE_DIR}/tests/data/booth-s1/calib/cube_marks.json
                   --front ${PROJECT_SOURCE_DIR}/tests/data/booth-s1/images/cube_front.jpg
                   --side ${PROJECT_SOURCE_DIR}/tests/data/booth-s1/images/cube_side.jpg
                   --out ${CMAKE_CURRENT_BINARY_DIR}/cameras-s1.json)
  add_test(NAME cli.host_calibrate_not_an_image
           COMMAND bodybooth-host calibrate
                   --cube ${PROJECT_SOURCE_DIR}/tests/data/booth-s1/calib/cube_marks.json
                   --front ${PROJECT_SOURCE_DIR}/tests/data/booth-s1/README.md
                   --side ${PROJECT_SOURCE_DIR}/tests/data/booth-s1/images/cube_side.jpg
                   --out ${CMAKE_CURRENT_BINARY_DIR}/cameras-bad.json)
  set_tests_properties(cli.host_calibrate_not_an_image PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(cli.host_calibrate_sample PROPERTIES FIXTURES_SETUP sample_cameras)
  add_test(NAME cli.host_reconstruct_sample
           COMMAND bodybooth-host reconstruct ${CMAKE_CURRENT_BINARY_DIR}/cli-scan-s1
                   --cameras ${CMAKE_CURRENT_BINARY_DIR}/cameras-s1.json)
  set_tests_properties(cli.host_reconstruct_sample PROPERTIES
                       FIXTURES_REQUIRED "sample_scan;sample_cameras" FIXTURES_SETUP sample_model
                       PASS_REGULAR_EXPRESSION "1 scans: 1 reconstructed, 0 failed")
  add_test(NAME cli.host_reconstruct_no_camera_file
           COMMAND bodybooth-host reconstruct ${CMAKE_CURRENT_BINARY_DIR}/cli-scan-s1
                   --cameras /nonexistent/cameras.json)
  set_tests_properties(cli.host_reconstruct_no_camera_file PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli.host_track_sample
           COMMAND bodybooth-host track --scan ${CMAKE_CURRENT_BINARY_DIR}/cli-scan-s1
                   --background ${PROJECT_SOURCE_DIR}/tests/data/booth-s1/images/background_front.jpg
                   --video ${PROJECT_SOURCE_DIR}/tests/data/booth-s1/tracking/frames
                   --out ${CMAKE_CURRENT_BINARY_DIR}/cli-track-s1)
  set_tests_properties(cli.host_track_sample PROPERTIES FIXTURES_REQUIRED sample_scan
                       FIXTURES_SETUP sample_angles
                       PASS_REGULAR_EXPRESSION "the legs were seen in 40 of 40 frames")
endif()

if(BODYBOOTH_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
