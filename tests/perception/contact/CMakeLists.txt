# SPc contact tests (docs/contact.md): cells at hand-computed positions, event thresholds with
# hysteresis, and the config file.
traverse_add_test(contact_detector_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/contact_detector_test.cpp
                  LIBS traverse_contact LABELS perception TIMEOUT 60)
traverse_add_test(contact_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/contact_config_test.cpp
                  LIBS traverse_contact LABELS perception TIMEOUT 60)
target_compile_definitions(contact_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
