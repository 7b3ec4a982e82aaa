# firmware: the executable's building blocks (config, cycle core, controllers) and its tools.

# Sources listed explicitly: the `stride` executable's main (a later issue) must not end up in the
# library.
add_library(stride_firmware_core STATIC
  src/config.cpp
  src/control_config.cpp
  src/cycle_core.cpp
  src/cycle_timing.cpp
  src/dds_config.cpp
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

# The `stride` executable's runtime: supervisor, command buffer, script, real-time loop, black box,
# reporter. A library of its own so that tests link exactly what the executable runs.
add_library(stride_firmware_runtime STATIC
  src/black_box.cpp
  src/command_buffer.cpp
  src/command_validation.cpp
  src/descent_monitor.cpp
  src/inner_controller.cpp
  src/json_text.cpp
  src/reporter.cpp
  src/rt_loop.cpp
  src/script.cpp
  src/sd_notify.cpp
  src/supervisor.cpp
)
target_link_libraries(stride_firmware_runtime PUBLIC stride_firmware_core Threads::Threads)
stride_target(stride_firmware_runtime)

# stride --config robot.yaml [--script FILE] ...: the firmware (src/main.cpp has the usage).
add_executable(stride src/main.cpp)
target_link_libraries(stride PRIVATE stride_firmware_runtime stride_comms)
stride_target(stride)

# ---- Install: the firmware, its checker, the example robot and scripts, the systemd service.
install(TARGETS stride stride-config-check RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY robots/stride_biped DESTINATION ${CMAKE_INSTALL_DATADIR}/stride/robots
  FILES_MATCHING PATTERN "*.yaml" PATTERN "*.urdf" PATTERN "*.md")
install(DIRECTORY scripts/ DESTINATION ${CMAKE_INSTALL_DATADIR}/stride/scripts
  FILES_MATCHING PATTERN "*.yaml" PATTERN "*.md")
install(FILES systemd/stride.sysusers.conf DESTINATION lib/sysusers.d RENAME stride.conf)
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/stride)
# /etc/stride/robot.yaml and stride.service name paths only known at install time (the prefix).
install(CODE "
  set(STRIDE_SRC_ROBOT_YAML \"${CMAKE_CURRENT_SOURCE_DIR}/robots/stride_biped/robot.yaml\")
  set(STRIDE_SRC_SERVICE \"${CMAKE_CURRENT_SOURCE_DIR}/systemd/stride.service.in\")
  set(STRIDE_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  set(STRIDE_DATADIR \"${CMAKE_INSTALL_DATADIR}\")
  include(\"${CMAKE_CURRENT_SOURCE_DIR}/systemd/install_generated.cmake\")
")
