# SP2 terrain learning (paper section 3.2; docs/terrain-learning.md): the node that binds the terrain
# learner to SP1's labelled points, the contact events, channels and a rate.
traverse_add_library(traverse_sp2_node SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp2_node.cpp
                     LIBS traverse_rcs_node traverse_msg traverse_terrain_learning traverse_contact)
