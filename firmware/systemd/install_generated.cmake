# Run at install time (install(CODE) in firmware/CMakeLists.txt sets STRIDE_SRC_ROBOT_YAML,
# STRIDE_SRC_SERVICE, STRIDE_BINDIR, STRIDE_DATADIR). Paths depend on the prefix chosen then,
# not at configure time: `cpack` installs with prefix /usr, `cmake --install` with whatever
# --prefix says, and the config and the unit must point at where the files really are.

# GNU convention: prefix /usr keeps its config in /etc, any other prefix in <prefix>/etc.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(confdir /etc/stride)
else()
  set(confdir ${CMAKE_INSTALL_PREFIX}/etc/stride)
endif()
set(robotdir ${CMAKE_INSTALL_PREFIX}/${STRIDE_DATADIR}/stride/robots/stride_biped)

function(stride_install_write dest content)
  set(full "$ENV{DESTDIR}${dest}")
  message(STATUS "Installing: ${full}")
  file(WRITE "${full}" "${content}")
  list(APPEND CMAKE_INSTALL_MANIFEST_FILES "${full}")
  set(CMAKE_INSTALL_MANIFEST_FILES "${CMAKE_INSTALL_MANIFEST_FILES}" PARENT_SCOPE)
endfunction()

# /etc/stride/robot.yaml: the example config with its URDF path (resolved relative to the YAML
# file) made relative to the config's new home. Relative rather than absolute so that the config
# also validates inside an unpacked package root (tests/install) before it is installed.
file(RELATIVE_PATH urdf "${confdir}" "${robotdir}/robot.urdf")
file(READ "${STRIDE_SRC_ROBOT_YAML}" yaml)
string(REGEX REPLACE "\nurdf: [^\n]*" "\nurdf: ${urdf}" yaml "${yaml}")
string(REPLACE "\n# Schema\n" "\n# Installed from ${robotdir}/robot.yaml: edit for this robot.\n#\n# Schema\n"
  yaml "${yaml}")
# An edited config survives a re-install on a live system; dpkg handles it (conffile) for the .deb.
if(EXISTS "$ENV{DESTDIR}${confdir}/robot.yaml" AND "$ENV{DESTDIR}" STREQUAL "")
  message(STATUS "Keeping: ${confdir}/robot.yaml (the example is ${robotdir}/robot.yaml)")
else()
  file(MAKE_DIRECTORY "$ENV{DESTDIR}${confdir}")
  stride_install_write("${confdir}/robot.yaml" "${yaml}")
endif()

set(STRIDE_BIN ${CMAKE_INSTALL_PREFIX}/${STRIDE_BINDIR}/stride)
set(STRIDE_CONF ${confdir}/robot.yaml)
set(STRIDE_DOC_README ${CMAKE_INSTALL_PREFIX}/${STRIDE_DATADIR}/doc/stride/README.md)
file(READ "${STRIDE_SRC_SERVICE}" unit)
string(CONFIGURE "${unit}" unit @ONLY)
file(MAKE_DIRECTORY "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
stride_install_write("${CMAKE_INSTALL_PREFIX}/lib/systemd/system/stride.service" "${unit}")
