# firmware: the executable's building blocks (config, cycle core, controllers) and its tools.

# Sources listed explicitly: the `stride` executable's main (a later issue) must not end up in the
# library.
add_library(stride_firmware_core STATIC
  src/config.cpp
  src/control_config.cpp
  src/cycle_core.cpp
  src/cycle_timing.cpp
  src/posture_hold.cpp
  src/walking_controller_adapter.cpp
  src/yaml_reader.cpp
)
target_include_directories(stride_firmware_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stride_firmware_core PUBLIC stride_hal stride_control yaml-cpp)
stride_target(stride_firmware_core)

# Validates a robot config and prints the bus loads: stride-config-check robot.yaml
add_executable(stride-config-check tools/stride_config_check.cpp)
target_link_libraries(stride-config-check PRIVATE stride_firmware_core)
stride_target(stride-config-check)
