# The fixed-memory runtime kernel (DESIGN.md sections 3 and 4). Each part is its own small library,
# declared in a .cmake file beside this one; traverse_rcs links them all.
set(TRAVERSE_RCS_PARTS "")
file(GLOB rcs_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${rcs_parts})
  include(${part})
endforeach()
add_library(traverse_rcs INTERFACE)
target_link_libraries(traverse_rcs INTERFACE ${TRAVERSE_RCS_PARTS})
