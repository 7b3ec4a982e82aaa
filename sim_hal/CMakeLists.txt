# sim_hal: the simulated robot (MuJoCo physics, simulated MIT drives, IMU and F/T sensors behind
# the same CAN buses as the real robot), the scenario runner and the `stride-sim` executable.
# Debian 12's imported mujoco::mujoco lists /usr/include/libqhull_r/ among its include directories,
# a directory that only libqhull-dev creates and libmujoco-dev does not depend on; CMake refuses
# to generate with a missing include path. So link the library file itself, which needs nothing
# of qhull's headers.
find_library(STRIDE_MUJOCO_LIBRARY NAMES mujoco REQUIRED)
find_path(STRIDE_MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
add_library(stride_mujoco INTERFACE)
target_link_libraries(stride_mujoco INTERFACE ${STRIDE_MUJOCO_LIBRARY})
target_include_directories(stride_mujoco SYSTEM INTERFACE ${STRIDE_MUJOCO_INCLUDE_DIR})

add_library(stride_sim STATIC
  src/gantry.cpp
  src/ground_truth.cpp
  src/json_writer.cpp
  src/localization_source.cpp
  src/lockstep_runner.cpp
  src/report.cpp
  src/scenario.cpp
  src/sim_config.cpp
  src/sim_drive.cpp
  src/sim_model.cpp
  src/sim_sensors.cpp
  src/simulator.cpp
  src/vcan_runner.cpp
  src/walking_controller_factory.cpp
)
target_include_directories(stride_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stride_sim
  PUBLIC stride_hal stride_firmware_core stride_mujoco Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model)
target_compile_definitions(stride_sim PRIVATE STRIDE_ROBOTS_DIR="${STRIDE_ROBOTS_DIR}")
stride_target(stride_sim)

add_executable(stride-sim tools/stride_sim.cpp tools/stepping_map.cpp)
target_link_libraries(stride-sim PRIVATE stride_sim stride_comms)
stride_target(stride-sim)
