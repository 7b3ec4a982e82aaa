# comms: Fast DDS telemetry and commands, the real-time hand-off ring, and the tools
# (stride-echo, stride-record, stride-cmd, stride-plot).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(STRIDE_FASTDDSGEN fastddsgen REQUIRED)

# The ring alone, header only and without Fast DDS: anything real-time may use it.
add_library(stride_comms_ring INTERFACE)
target_include_directories(stride_comms_ring INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# ---- Types, generated at build time from the IDL (the one source; comms/msg/*.msg are the ROS 2
# twins, checked by tests/comms/msg_twins_test.py). fastddsgen writes code for an IDL file and the
# files it includes; both are named so that the outputs are known in advance.
set(STRIDE_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/idl)
set(STRIDE_IDL_FILES ${STRIDE_IDL_DIR}/ros2_builtin.idl ${STRIDE_IDL_DIR}/stride_msgs.idl)
set(STRIDE_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(STRIDE_GEN_SOURCES)
set(STRIDE_GEN_OUTPUTS)
foreach(idl ros2_builtin stride_msgs)
  list(APPEND STRIDE_GEN_SOURCES ${STRIDE_GEN_DIR}/${idl}.cxx ${STRIDE_GEN_DIR}/${idl}PubSubTypes.cxx)
  list(APPEND STRIDE_GEN_OUTPUTS ${STRIDE_GEN_DIR}/${idl}.cxx ${STRIDE_GEN_DIR}/${idl}PubSubTypes.cxx
    ${STRIDE_GEN_DIR}/${idl}.h ${STRIDE_GEN_DIR}/${idl}PubSubTypes.h)
endforeach()
add_custom_command(
  OUTPUT ${STRIDE_GEN_OUTPUTS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${STRIDE_GEN_DIR}
  # -typeros2: ROS 2 type names (stride_msgs::msg::dds_::JointStates_); -cs: identifiers are case
  # sensitive, as in C++.
  COMMAND ${STRIDE_FASTDDSGEN} -typeros2 -cs -replace -d ${STRIDE_GEN_DIR} -I ${STRIDE_IDL_DIR}
          ${STRIDE_IDL_FILES} > ${STRIDE_GEN_DIR}/fastddsgen.log
  DEPENDS ${STRIDE_IDL_FILES}
  COMMENT "fastddsgen -typeros2: stride_msgs"
  VERBATIM)

# Generated code is not ours: compiled apart, without -Werror and with warnings off; its headers
# are SYSTEM so that including them does not bring its warnings into our code either.
add_library(stride_comms_msgs OBJECT ${STRIDE_GEN_SOURCES})
target_compile_options(stride_comms_msgs PRIVATE -w)
target_include_directories(stride_comms_msgs SYSTEM PUBLIC ${STRIDE_GEN_DIR})
target_link_libraries(stride_comms_msgs PUBLIC fastrtps fastcdr)

add_library(stride_comms STATIC
  src/command_listener.cpp
  src/conversions.cpp
  src/firmware_telemetry.cpp
  src/localization_publisher.cpp
  src/participant.cpp
  src/robot_clock.cpp
  src/snapshot_fill.cpp
  src/telemetry_bridge.cpp
  src/topic_tap.cpp
  src/topics.cpp
)
target_include_directories(stride_comms PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stride_comms
  PUBLIC stride_comms_ring stride_comms_msgs stride_firmware_runtime fastrtps fastcdr Threads::Threads)
stride_target(stride_comms)

# ---- Tools.
add_executable(stride-echo tools/stride_echo.cpp)
target_link_libraries(stride-echo PRIVATE stride_comms)
stride_target(stride-echo)

add_executable(stride-record tools/stride_record.cpp)
target_link_libraries(stride-record PRIVATE stride_comms)
stride_target(stride-record)

add_executable(stride-cmd tools/stride_cmd.cpp)
target_link_libraries(stride-cmd PRIVATE stride_comms)
stride_target(stride-cmd)

# stride-plot: a python3 script, put beside the executables (build/<preset>/bin).
configure_file(tools/stride-plot ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/stride-plot COPYONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
                   WORLD_EXECUTE)

install(TARGETS stride-echo stride-record stride-cmd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS tools/stride-plot DESTINATION ${CMAKE_INSTALL_BINDIR})
