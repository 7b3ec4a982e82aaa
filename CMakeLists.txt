cmake_minimum_required(VERSION 3.25)
project(stride VERSION 0.1.0 LANGUAGES C CXX)

# Project-wide settings. Third-party headers are included as SYSTEM so -Werror
# applies to our code only.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(STRIDE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(STRIDE_BUILD_TESTS "Build the tests" ON)
option(STRIDE_BUILD_BENCHMARKS "Build the benchmarks" ON)

if(STRIDE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings as errors on every target the project defines.
function(stride_target target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
endfunction()

include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(mujoco REQUIRED)

# Root of the robot descriptions and configs shipped with the firmware.
set(STRIDE_ROBOTS_DIR ${CMAKE_SOURCE_DIR}/firmware/robots)
set(STRIDE_TOOLCHAIN_DIR ${CMAKE_SOURCE_DIR}/toolchain)

add_subdirectory(hal)
add_subdirectory(control)
add_subdirectory(comms)
add_subdirectory(firmware)
add_subdirectory(sim_hal)

# Installed here rather than in sim_hal/, which the simulator's owners keep to itself.
install(TARGETS stride-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# ---- Package: `cpack` in the build directory makes stride_<version>_<arch>.deb (README,
# Deployment). Always laid out for prefix /usr, whatever CMAKE_INSTALL_PREFIX says.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME stride)
set(CPACK_PACKAGE_VENDOR stride)
set(CPACK_PACKAGE_CONTACT "stride maintainers <stride@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "stride biped walking firmware, simulator and DDS tools")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
# The package is for the architecture the binaries were built for: the build host's, unless
# cross-compiling, where dpkg on the host would name the wrong one.
if(CMAKE_CROSSCOMPILING)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
    set(stride_deb_arch arm64)
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|amd64)$")
    set(stride_deb_arch amd64)
  else()
    set(stride_deb_arch ${CMAKE_SYSTEM_PROCESSOR})
  endif()
else()
  execute_process(COMMAND dpkg --print-architecture OUTPUT_VARIABLE stride_deb_arch
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(stride_deb_arch)
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${stride_deb_arch})
endif()
find_program(STRIDE_DPKG_SHLIBDEPS dpkg-shlibdeps)
# Cross-compiled, dpkg-shlibdeps would look the target's libraries up in the host's dpkg database.
if(STRIDE_DPKG_SHLIBDEPS AND NOT CMAKE_CROSSCOMPILING)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  # Appended to what dpkg-shlibdeps finds: postinst creates the user with one or the other.
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd | adduser")
else()
  # Debian 12's runtime packages for what the executables link (keep in step with
  # toolchain/packages.txt).
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "libc6, libgcc-s1, libstdc++6, libyaml-cpp0.7, liburdfdom-model3.0, libfastrtps2.9, libfastcdr1, libmujoco2.2.2, systemd | adduser")
endif()
# stride-plot is python; `ip link` sets the CAN bitrate.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3, python3-numpy, python3-matplotlib, iproute2, can-utils")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${CMAKE_SOURCE_DIR}/firmware/systemd/deb/postinst
  ${CMAKE_SOURCE_DIR}/firmware/systemd/deb/prerm
  ${CMAKE_SOURCE_DIR}/firmware/systemd/deb/postrm
  ${CMAKE_SOURCE_DIR}/firmware/systemd/deb/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)

if(STRIDE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
