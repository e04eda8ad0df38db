# BG1 behaviours from a state table (DESIGN.md section 7; paper section 5) and their config
# loader. Reads the follower's result and mode, hence the link.
traverse_add_library(traverse_behaviours
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/behaviour_table.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/behaviours_config.cpp
  LIBS traverse_follower traverse_msg traverse_rcs_base traverse_rcs_config)
