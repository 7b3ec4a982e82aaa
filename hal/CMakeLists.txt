# hal: CAN frames, buses (SocketCAN, in-process), drive and sensor codecs, the robot HAL over CAN.
file(GLOB STRIDE_HAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(stride_hal STATIC ${STRIDE_HAL_SOURCES})
target_include_directories(stride_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stride_hal PUBLIC Threads::Threads)
stride_target(stride_hal)

file(GLOB STRIDE_HAL_TOOLS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
foreach(src ${STRIDE_HAL_TOOLS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE stride_hal)
  stride_target(${name})
endforeach()
