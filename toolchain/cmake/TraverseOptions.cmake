# Compiler set-up shared by every target: ccache, sanitizers, and the warning set for our code.

find_program(TRAVERSE_CCACHE ccache)
if(TRAVERSE_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${TRAVERSE_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${TRAVERSE_CCACHE})
endif()

if(TRAVERSE_SANITIZE)
  set(_traverse_sanitize_list ${TRAVERSE_SANITIZE})
  # -fsanitize=undefined leaves out float-cast-overflow (a NaN or out-of-range double cast to an
  # integer, e.g. a NaN DBC factor in the codec): undefined behaviour that must fail a test too.
  if("undefined" IN_LIST _traverse_sanitize_list)
    list(APPEND _traverse_sanitize_list float-cast-overflow)
  endif()
  list(JOIN _traverse_sanitize_list "," _traverse_sanitizers)
  # Sanitizers apply to everything (GoogleTest included) so that instrumented and plain code mix
  # only at the C library boundary. Any UB report fails the test instead of scrolling by.
  add_compile_options(-fsanitize=${_traverse_sanitizers} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_traverse_sanitizers})
endif()

if(TRAVERSE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TRAVERSE_FUZZ needs clang (libFuzzer): use the fuzz preset")
  endif()
  # Coverage instrumentation everywhere; the fuzzer's main is linked into the fuzz targets only.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Warnings for Traverse's own targets: link this interface library (traverse_add_library does).
add_library(traverse_warnings INTERFACE)
target_compile_options(traverse_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion)
if(TRAVERSE_WERROR)
  target_compile_options(traverse_warnings INTERFACE -Werror)
endif()

# A library of ours: name, then SOURCES and LIBS. Header-only when no sources are given.
function(traverse_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  if(ARG_SOURCES)
    add_library(${name} STATIC ${ARG_SOURCES})
    target_link_libraries(${name} PUBLIC ${ARG_LIBS} PRIVATE traverse_warnings)
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE ${ARG_LIBS})
  endif()
endfunction()

# An executable of ours, with the same warning set.
function(traverse_add_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} traverse_warnings)
endfunction()

# Adds every subfolder of the current folder that has a CMakeLists.txt (one module each).
function(traverse_add_subdirectories)
  file(GLOB dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
  foreach(dir ${dirs})
    if(EXISTS ${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endfunction()
