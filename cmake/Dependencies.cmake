# Every third-party dependency in one place, as imported targets.
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs video calib3d stitching videoio)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)

add_library(bodybooth::opencv INTERFACE IMPORTED)
target_include_directories(bodybooth::opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bodybooth::opencv INTERFACE opencv_core opencv_imgproc opencv_imgcodecs)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  if(BODYBOOTH_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
  endif()
endif()
