# Install and package tests (label unit).
#   test_sd_notify   the systemd notification protocol the service's watchdog runs on
#   install_package  the .deb: built from the install rules, unpacked into a scratch root, its
#                    stride run from there (--help, --check of the installed /etc config)
add_executable(test_sd_notify sd_notify_test.cpp)
target_link_libraries(test_sd_notify PRIVATE stride_firmware_runtime GTest::gtest_main)
stride_target(test_sd_notify)
gtest_discover_tests(test_sd_notify PROPERTIES LABELS unit)

find_program(STRIDE_DPKG_DEB dpkg-deb)
if(STRIDE_DPKG_DEB)
  add_test(NAME install_package
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/package)
  set_tests_properties(install_package PROPERTIES LABELS unit TIMEOUT 180)
endif()
