# SPc contact sensing (paper section 3.1; DESIGN.md section 1; docs/contact.md): bumper, infrared,
# slip and motor-current resistance to contact cost cells and events, and the config loader.
traverse_add_library(traverse_contact
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/contact_detector.cpp
                             ${CMAKE_CURRENT_SOURCE_DIR}/contact_config.cpp
                     LIBS traverse_vehicle_frame traverse_msg traverse_rcs_config)
