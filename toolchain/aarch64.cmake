# Cross build for aarch64 (the robot's computer): Debian 12's cross compiler
# (g++-aarch64-linux-gnu) against the arm64 sysroot toolchain/aarch64-sysroot makes, binaries run
# on the build host under qemu-aarch64 (ctest, gtest discovery). Used by the `aarch64` preset:
#   toolchain/aarch64-sysroot && cmake --preset aarch64 && cmake --build --preset aarch64
# STRIDE_AARCH64_SYSROOT names another sysroot (a Debian 12 arm64 tree with the -dev packages of
# toolchain/packages-arm64.txt, merged /usr, relative library links).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(STRIDE_AARCH64_SYSROOT "${CMAKE_CURRENT_LIST_DIR}/../build/aarch64-sysroot" CACHE PATH
    "Debian 12 arm64 sysroot (toolchain/aarch64-sysroot)")
get_filename_component(STRIDE_AARCH64_SYSROOT "${STRIDE_AARCH64_SYSROOT}" ABSOLUTE)
if(NOT EXISTS "${STRIDE_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu/libc.so")
  message(FATAL_ERROR "No arm64 sysroot at ${STRIDE_AARCH64_SYSROOT}: run toolchain/aarch64-sysroot")
endif()

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_SYSROOT "${STRIDE_AARCH64_SYSROOT}")
# Libraries, headers and CMake packages from the sysroot only; programs (fastddsgen, dpkg-deb,
# python3) from the host.
set(CMAKE_FIND_ROOT_PATH "${STRIDE_AARCH64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Shared libraries' own dependencies (Fast DDS -> foonathan-memory, kdl_parser -> ROS' urdf...)
# are found by the linker in the sysroot, never on the host.
set(_stride_rpath_link
    "-Wl,-rpath-link,${STRIDE_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu -Wl,-rpath-link,${STRIDE_AARCH64_SYSROOT}/usr/lib")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_stride_rpath_link}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "${_stride_rpath_link}")

# pkg-config (pkg_check_modules and the packages that call it) reads the sysroot's .pc files.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${STRIDE_AARCH64_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${STRIDE_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${STRIDE_AARCH64_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# add_test(COMMAND <target>) and gtest discovery run the aarch64 binaries through this: the dynamic
# loader and every shared library come from the sysroot (-L), the host's amd64 ones are never seen.
find_program(STRIDE_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static
             PATHS /usr/bin NO_CMAKE_FIND_ROOT_PATH)
if(STRIDE_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${STRIDE_QEMU_AARCH64};-L;${STRIDE_AARCH64_SYSROOT}")
else()
  message(WARNING "qemu-aarch64 not found (Debian: qemu-user): aarch64 tests cannot run")
endif()
