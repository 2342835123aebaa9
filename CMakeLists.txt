cmake_minimum_required(VERSION 3.25)
project(bodybooth VERSION 0.1.0 DESCRIPTION "Push-button booth that turns a person into an animatable 3D body model" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(BODYBOOTH_WERROR "Treat compiler warnings as errors" OFF)
set(BODYBOOTH_SANITIZERS "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")
option(BUILD_TESTING "Build the tests" ON)
option(BODYBOOTH_BUILD_BENCHMARKS "Build the benchmarks in tests/bench" ON)
option(BODYBOOTH_BUILD_HOST "Build the host side (off for the booth's board)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Warnings)
include(Sanitizers)
include(Dependencies)

add_subdirectory(common)
add_subdirectory(appliance)
if(BODYBOOTH_BUILD_HOST)
  add_subdirectory(host)
endif()

include(Packaging)

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
