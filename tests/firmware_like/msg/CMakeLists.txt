# Tests of the message catalog: module verbs, field metadata against the struct layouts, schemas.
traverse_add_test(msg_catalog_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/capacities_test.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/command_verbs_test.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/field_info_test.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/schema_text_test.cpp
                  LIBS traverse_msg traverse_msg_schema traverse_rcs_base)
