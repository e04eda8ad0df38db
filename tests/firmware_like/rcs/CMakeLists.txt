# Each part of the kernel declares its test binaries in its own .cmake file here.
file(GLOB rcs_test_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${rcs_test_parts})
  include(${part})
endforeach()
