# Cross-compiling the appliance for the booth's board: arm64 (aarch64) Debian 12, from an
# x86_64 Debian 12 machine, against a sysroot made by tests/arm64/make-sysroot.sh; target
# programs (tests, gtest discovery) run under qemu-user.
#
#   cmake -S . -B build/arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-debian-bookworm.cmake \
#         -DARM64_SYSROOT=/path/to/sysroot -DBODYBOOTH_BUILD_HOST=OFF
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

if(NOT ARM64_SYSROOT)
  if(DEFINED ENV{ARM64_SYSROOT})
    set(ARM64_SYSROOT "$ENV{ARM64_SYSROOT}")
  else()
    set(ARM64_SYSROOT "/var/cache/bodybooth/arm64-sysroot")
  endif()
endif()
set(ARM64_SYSROOT "${ARM64_SYSROOT}" CACHE PATH "arm64 Debian 12 sysroot")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES ARM64_SYSROOT)
if(NOT EXISTS "${ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu")
  message(FATAL_ERROR "ARM64_SYSROOT=${ARM64_SYSROOT} is not an arm64 sysroot "
                      "(tests/arm64/make-sysroot.sh makes one)")
endif()

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_SYSROOT "${ARM64_SYSROOT}")
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# Headers, libraries and package files from the sysroot only; programs from the host.
set(CMAKE_FIND_ROOT_PATH "${ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config must read the sysroot's .pc files only (LIBDIR, not PATH: the host's would be
# read silently otherwise) and prefix their paths with the sysroot.
set(ENV{PKG_CONFIG_DIR} "")
set(ENV{PKG_CONFIG_LIBDIR}
    "${ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${ARM64_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${ARM64_SYSROOT}")

find_program(QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR "${QEMU_AARCH64};-L;${ARM64_SYSROOT}")
