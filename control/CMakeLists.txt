# control: pure computation (model, estimation, planning, stabilizer, FSM, IK). Eigen and urdfdom
# only: no sockets, threads, clocks or allocating logging. Every .cpp in src/ is part of it.
file(GLOB STRIDE_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(stride_control STATIC ${STRIDE_CONTROL_SOURCES})
target_include_directories(stride_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(stride_control SYSTEM PUBLIC ${urdfdom_INCLUDE_DIRS})
target_link_libraries(stride_control PUBLIC Eigen3::Eigen ${urdfdom_LIBRARIES})
stride_target(stride_control)
# Debug builds: Eigen can check that nothing allocates where a test forbids it
# (Eigen::internal::set_is_malloc_allowed(false), see tests/walking_scenarios/walking_alloc_test).
# Public, so that every translation unit sees the same Eigen allocation functions.
target_compile_definitions(stride_control PUBLIC $<$<CONFIG:Debug>:EIGEN_RUNTIME_NO_MALLOC>)
