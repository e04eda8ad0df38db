# The dependency rule (DESIGN.md section 2, docs/architecture.md) checked on every #include of the
# tree, and shown to fail on a small tree whose layers point the wrong way (wrong_way/).
add_test(NAME layers COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                             -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
add_test(NAME layers_refuse_wrong_way
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/wrong_way
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(layers_refuse_wrong_way PROPERTIES PASS_REGULAR_EXPRESSION
  "4 include\\(s\\) point the wrong way:.*bad_kernel.hpp.*sim/world.*bad_board.cpp.*bad_follower.hpp.*channel.hpp.*TRAVERSE_SIM")
