# control: pure computation (model, estimation, planning, stabilizer, FSM, IK). Eigen and urdfdom
# only: no sockets, threads, clocks or allocating logging. Every .cpp in src/ is part of it.
file(GLOB STRIDE_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(stride_control STATIC ${STRIDE_CONTROL_SOURCES})
target_include_directories(stride_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(stride_control SYSTEM PUBLIC ${urdfdom_INCLUDE_DIRS})
target_link_libraries(stride_control PUBLIC Eigen3::Eigen ${urdfdom_LIBRARIES})
stride_target(stride_control)
