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

if(STRIDE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
