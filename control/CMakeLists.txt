# control: pure computation (model, estimation, planning, stabilizer, FSM, IK). Eigen and urdfdom
# only: no sockets, threads, clocks or allocating logging. Every .cpp in src/ is part of it.
file(GLOB STRIDE_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
function(stride_control_library name)
  add_library(${name} STATIC ${STRIDE_CONTROL_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_include_directories(${name} SYSTEM PUBLIC ${urdfdom_INCLUDE_DIRS})
  target_link_libraries(${name} PUBLIC Eigen3::Eigen ${urdfdom_LIBRARIES})
  stride_target(${name})
endfunction()

stride_control_library(stride_control)
# Debug builds: Eigen can check that nothing allocates where a test forbids it
# (Eigen::internal::set_is_malloc_allowed(false), see tests/walking_scenarios/walking_alloc_test).
# Public, so that every translation unit sees the same Eigen allocation functions.
target_compile_definitions(stride_control PUBLIC $<$<CONFIG:Debug>:EIGEN_RUNTIME_NO_MALLOC>)

# Other builds (CI builds release only): a second copy with assertions on and Eigen's malloc check
# compiled in, for the test that runs the controller's whole step with allocation forbidden
# (tests/control/test_walking_controller_loop.cpp, built a second time against it). -UNDEBUG
# comes after the build type's -DNDEBUG on the command line, so the asserts are live.
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  stride_control_library(stride_control_checked)
  target_compile_definitions(stride_control_checked PUBLIC EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(stride_control_checked PUBLIC -UNDEBUG)
endif()
