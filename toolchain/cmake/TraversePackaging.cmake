# Debian packages of the vehicle image (docs/building.md "Packages", docs/vehicle.md "Packages and
# the systemd unit"): `cpack -G DEB` in a host, aarch64 or armhf build folder writes
# traverse-vehicle_<version>_<amd64|arm64|armhf>.deb with what a robot's board needs and nothing
# of the host's tools: the programs with an install() rule (traverse-vehicle), the controller's
# configuration under /etc/traverse (conffiles, so local edits survive upgrades), the systemd
# unit and the system user. toolchain/package.sh builds all three.

# cpack installs through the build folder's install rules; without this it would first build
# `all` (every test and, on the host, the simulator), while the package holds one program, which
# toolchain/package.sh builds. `ninja install` then builds nothing either: build first.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

set(TRAVERSE_PACKAGE_MAINTAINER "Traverse maintainers <maintainers@users.noreply.traverse.example>"
    CACHE STRING "The Maintainer field of the .deb packages (a team fielding robots puts itself here)")

# The configuration the vehicle image reads (ControllerBoard::init and the vehicle files), laid
# out as in config/ so the vehicle files' relative paths (config_dir = "..") hold in /etc/traverse.
# Left out: the simulator's camera rig, the channel placement example, the courses and the demo
# board (host-only or documentation).
set(_traverse_config ${PROJECT_SOURCE_DIR}/config)
file(GLOB _traverse_etc_top CONFIGURE_DEPENDS ${_traverse_config}/*.toml)
list(REMOVE_ITEM _traverse_etc_top ${_traverse_config}/sim_cameras.toml
     ${_traverse_config}/channels.example.toml)
list(APPEND _traverse_etc_top ${_traverse_config}/vehicle.dbc)
file(GLOB _traverse_etc_controller CONFIGURE_DEPENDS ${_traverse_config}/controller/*.toml)
file(GLOB _traverse_etc_vehicle CONFIGURE_DEPENDS ${_traverse_config}/vehicle/*.toml)
# color_model.toml's a priori models ([[prior]] file = "color_models/...").
file(GLOB _traverse_etc_color_models CONFIGURE_DEPENDS ${_traverse_config}/color_models/*.trvs)

set(_traverse_conffiles "")
foreach(sub IN ITEMS top controller vehicle color_models)
  set(destination /etc/traverse)
  if(NOT sub STREQUAL "top")
    set(destination /etc/traverse/${sub})
  endif()
  install(FILES ${_traverse_etc_${sub}} DESTINATION ${destination})
  foreach(file IN LISTS _traverse_etc_${sub})
    get_filename_component(name ${file} NAME)
    string(APPEND _traverse_conffiles "${destination}/${name}\n")
  endforeach()
endforeach()
file(WRITE ${CMAKE_BINARY_DIR}/packaging/conffiles "${_traverse_conffiles}")

# /lib, not /usr/lib: where Debian 12 (the boards' release) puts packaged units and sysusers.d.
install(FILES ${PROJECT_SOURCE_DIR}/packaging/systemd/traverse-vehicle@.service
        DESTINATION /lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/sysusers.d/traverse-vehicle.conf
        DESTINATION /usr/lib/sysusers.d)

# Debian's names for the target: the packages' Architecture field and file names.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(_traverse_deb_arch arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
  set(_traverse_deb_arch armhf)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(_traverse_deb_arch amd64)
else()
  message(FATAL_ERROR "packaging: no Debian architecture known for ${CMAKE_SYSTEM_PROCESSOR}")
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME traverse-vehicle)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "${TRAVERSE_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Traverse vehicle image: a 4D/RCS off-road robot controller in real time")
# The extended description (CPack indents it under the summary line).
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "traverse-vehicle runs the Traverse controller (stereo perception, world
models, planning and the drive-base link) against the devices a vehicle file
names: SocketCAN, serial GPS and IMU, stereo cameras. The package holds the
program, the controller's configuration in /etc/traverse and the systemd unit
traverse-vehicle@.service (Type=notify with a watchdog, SCHED_FIFO and
mlockall through CAP_SYS_NICE and CAP_IPC_LOCK).")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${_traverse_deb_arch})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # traverse-vehicle_<version>_<arch>.deb
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_BINARY_DIR}/packaging/conffiles ${PROJECT_SOURCE_DIR}/packaging/debian/postinst
    ${PROJECT_SOURCE_DIR}/packaging/debian/prerm ${PROJECT_SOURCE_DIR}/packaging/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# Depends: dpkg-shlibdeps on every program in the staged package, run for the target
# architecture against its sysroot's libraries (packaging/debian_depends.cmake, run by cpack
# after staging; CPack's own SHLIBDEPS cannot see the cross sysroots' libraries).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS OFF)
set(CPACK_TRAVERSE_DEB_ARCH ${_traverse_deb_arch})
set(CPACK_TRAVERSE_SYSROOT_LIB "")
if(CMAKE_CROSSCOMPILING)
  set(CPACK_TRAVERSE_SYSROOT_LIB /usr/${TRAVERSE_TRIPLE}/lib)
endif()
set(CPACK_PRE_BUILD_SCRIPTS ${PROJECT_SOURCE_DIR}/packaging/debian_depends.cmake)
# dist/ in the source tree, where toolchain/package.sh collects the three.
set(CPACK_OUTPUT_FILE_PREFIX ${PROJECT_SOURCE_DIR}/dist)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/_cpack)

include(CPack)
