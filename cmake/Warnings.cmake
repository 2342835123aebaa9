# Strict warnings for every bodybooth target; -Werror in the ci preset.
add_library(bodybooth_warnings INTERFACE)
target_compile_options(bodybooth_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wpedantic -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(BODYBOOTH_WERROR)
  target_compile_options(bodybooth_warnings INTERFACE -Werror)
endif()

# bodybooth_library(NAME SOURCES... DEPS...) — one library per folder, linking only downwards.
function(bodybooth_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE bodybooth_warnings)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
