bodybooth_library(bodybooth_web
  SOURCES password.cpp users.cpp console.cpp
  DEPS bodybooth_store bodybooth_static_files bodybooth_camera bodybooth_link bodybooth_wire bodybooth_log bodybooth_config nlohmann_json::nlohmann_json
       OpenSSL::Crypto)

# The pages, staged in the build tree (${PROJECT_BINARY_DIR}/web: `web.assets` for a console
# run from the build tree, and the tests') with the three.js modules the scan page's 3D view
# uses, taken at build time from Debian's libjs-three (no CDN); installed where the host
# package serves them from (console.cpp's default for `web.assets`).
set(three_dir /usr/share/javascript/three)
set(three_files build/three.module.js examples/jsm/loaders/GLTFLoader.js
                examples/jsm/controls/OrbitControls.js)
foreach(f IN LISTS three_files)
  if(NOT EXISTS ${three_dir}/${f})
    message(FATAL_ERROR "${three_dir}/${f} is missing: install Debian's libjs-three "
                        "(.ci/install-deps does)")
  endif()
endforeach()
file(GLOB_RECURSE web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/*)
set(web_stage ${PROJECT_BINARY_DIR}/web)
set(web_stamp ${CMAKE_CURRENT_BINARY_DIR}/web.stamp)
set(copy_three)
foreach(f IN LISTS three_files)
  list(APPEND copy_three COMMAND ${CMAKE_COMMAND} -E copy ${three_dir}/${f}
                                 ${web_stage}/vendor/three/${f})
endforeach()
add_custom_command(
  OUTPUT ${web_stamp}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${web_stage}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/assets ${web_stage}
  ${copy_three}
  COMMAND ${CMAKE_COMMAND} -E copy /usr/share/doc/libjs-three/copyright
          ${web_stage}/vendor/three/copyright
  COMMAND ${CMAKE_COMMAND} -E touch ${web_stamp}
  DEPENDS ${web_sources}
  COMMENT "Staging the console's pages and three.js in ${web_stage}")
add_custom_target(bodybooth_web_assets ALL DEPENDS ${web_stamp})
install(DIRECTORY ${web_stage}/ DESTINATION share/bodybooth/web COMPONENT host)
