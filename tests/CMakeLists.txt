find_package(GTest REQUIRED)
include(GoogleTest)

# Labels: unit (fast, any build), vcan (through toolchain/vcan-run, release only),
# scenario (closed-loop MuJoCo, release), long (limit sweeps, never in CI), aarch64 (cross build:
# tests/aarch64, under qemu-aarch64).
foreach(sub hal control walking sim firmware comms walking_scenarios supervisor hil install aarch64)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
