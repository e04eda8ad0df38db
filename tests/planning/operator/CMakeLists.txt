# The operator gate: every attack case of issue 27 item 4 as its own test, and 1,000 bad commands.
traverse_add_test(operator_gate_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/operator_gate_test.cpp
                  LIBS traverse_operator_gate TIMEOUT 60)
