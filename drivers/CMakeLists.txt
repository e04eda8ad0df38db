# The vehicle boundary (DESIGN.md section 5): can/, serial/, udp/, vehicle/ (the protocol as data),
# camera/. Each subfolder with a CMakeLists.txt is one driver.
file(GLOB driver_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${driver_dirs})
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
