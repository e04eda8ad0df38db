#The process - wide allocation counter(allocation_counter.hpp).Not one of traverse_rcs's parts:
#linking it replaces malloc and operator new, which only tests and reporting programs want.
traverse_add_library(traverse_allocation_counter SOURCES ${CMAKE_CURRENT_LIST_DIR} /
                     allocation_counter.cpp LIBS traverse_rcs_thread_start)
