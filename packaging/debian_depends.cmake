# Run by cpack (CPACK_PRE_BUILD_SCRIPTS, toolchain/cmake/TraversePackaging.cmake) once the package
# is staged: sets CPACK_DEBIAN_PACKAGE_DEPENDS from what the staged programs link, for the target
# architecture. dpkg-shlibdeps finds a cross sysroot's libraries with -l; Debian's cross
# toolchain packages describe them in their shlibs and symbols files as libc6:arm64 or
# libgcc-s1-armhf-cross, which on the board are libc6 and libgcc-s1, so those names are mended
# here. A library whose shlibs entry carries no version (libstdc++6 in the cross packages) gets
# the version of the toolchain package it came from: a program built with GCC 12 needs GCC 12's
# libstdc++.
set(arch ${CPACK_TRAVERSE_DEB_ARCH})
set(staged ${CPACK_TEMPORARY_INSTALL_DIRECTORY})
file(GLOB_RECURSE candidates LIST_DIRECTORIES false ${staged}/usr/bin/*)
set(programs "")
foreach(file IN LISTS candidates)
  file(READ ${file} magic LIMIT 4 HEX)
  if(magic STREQUAL "7f454c46")
    list(APPEND programs ${file})
  endif()
endforeach()
if(NOT programs)
  message(FATAL_ERROR "packaging: no program staged in ${staged}/usr/bin")
endif()

# dpkg-shlibdeps wants a debian/control above its working folder.
set(work ${CPACK_TOPLEVEL_DIRECTORY}/shlibdeps)
file(MAKE_DIRECTORY ${work}/debian)
file(WRITE ${work}/debian/control
     "Source: traverse\n\nPackage: traverse-vehicle\nArchitecture: any\n")
set(search "")
if(CPACK_TRAVERSE_SYSROOT_LIB)
  set(search -l${CPACK_TRAVERSE_SYSROOT_LIB})
endif()
execute_process(COMMAND dpkg-architecture -a ${arch} -c dpkg-shlibdeps -O ${search} ${programs}
                WORKING_DIRECTORY ${work} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "shlibs:Depends=([^\n]+)")
  message(FATAL_ERROR "packaging: dpkg-shlibdeps for ${arch} failed (${rc}):\n${err}${out}")
endif()
string(REPLACE ", " ";" raw "${CMAKE_MATCH_1}")

set(depends "")
foreach(dep IN LISTS raw)
  # "libc6:arm64 (>= 2.36)", "libgcc-s1-armhf-cross (>= 4.3)", "libstdc++6:arm64"
  string(REGEX MATCH "^([^ :(]+)(:[a-z0-9]+)? *(\\(.*\\))?$" ok "${dep}")
  if(NOT ok)
    message(FATAL_ERROR "packaging: cannot read the dependency '${dep}'")
  endif()
  set(name ${CMAKE_MATCH_1})
  set(version "${CMAKE_MATCH_3}")
  set(cross_package "")
  if(name MATCHES "^(.+)-${arch}-cross$")
    set(cross_package ${name})
    set(name ${CMAKE_MATCH_1})
  elseif(CPACK_TRAVERSE_SYSROOT_LIB)
    set(cross_package ${name}-${arch}-cross)
  endif()
  if(version STREQUAL "" AND cross_package)
    execute_process(COMMAND dpkg-query -W -f=\${Version} ${cross_package}
                    RESULT_VARIABLE qrc OUTPUT_VARIABLE full ERROR_QUIET)
    # 12.2.0-14cross1 -> 12.2.0
    if(qrc EQUAL 0 AND full MATCHES "^([0-9][0-9.]*)")
      set(version "(>= ${CMAKE_MATCH_1})")
    endif()
  endif()
  if(version STREQUAL "")
    list(APPEND depends "${name}")
  else()
    list(APPEND depends "${name} ${version}")
  endif()
endforeach()
list(JOIN depends ", " CPACK_DEBIAN_PACKAGE_DEPENDS)
message(STATUS "packaging: Depends (${arch}): ${CPACK_DEBIAN_PACKAGE_DEPENDS}")
