# Every third-party dependency in one place, as imported targets.
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs video calib3d stitching videoio)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# The booth's hardware: libgpiod 1.6 (C++ bindings) and libcamera 0.0.3.
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiodcxx>=1.6)
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera>=0.0.3)
# The appliance ↔ host link: protobuf frames over Boost.Asio with OpenSSL.
find_package(Protobuf 3.21 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL 3 REQUIRED)
find_package(JPEG REQUIRED)
if(BODYBOOTH_BUILD_HOST)
  find_package(SQLite3 REQUIRED)
endif()

# Boost 1.74's Asio needs <utility> before its headers with GCC 12 in C++20 (DESIGN.md).
add_library(bodybooth::asio INTERFACE IMPORTED)
target_link_libraries(bodybooth::asio INTERFACE Boost::headers OpenSSL::SSL OpenSSL::Crypto
                                                Threads::Threads)
target_compile_definitions(bodybooth::asio INTERFACE BOOST_ASIO_NO_DEPRECATED
                                                     BOOST_ASIO_NO_TS_EXECUTORS)

add_library(bodybooth::opencv INTERFACE IMPORTED)
target_include_directories(bodybooth::opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bodybooth::opencv INTERFACE opencv_core opencv_imgproc opencv_imgcodecs)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  if(BODYBOOTH_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
  endif()
endif()
