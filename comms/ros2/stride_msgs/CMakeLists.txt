# A ROS 2 message package of stride's types (not part of stride's own build: it needs a ROS 2
# installation). Every .msg in msg/ (comms/msg/) is generated; the list is read from the folder so
# a type added to the IDL and its twin needs no change here.
cmake_minimum_required(VERSION 3.16)
project(stride_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

file(GLOB msg_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg")
rosidl_generate_interfaces(${PROJECT_NAME} ${msg_files}
  DEPENDENCIES builtin_interfaces std_msgs)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
