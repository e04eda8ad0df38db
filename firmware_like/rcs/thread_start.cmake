#Helper threads started so that their own start - up is over before the caller goes on.
traverse_add_library(traverse_rcs_thread_start SOURCES ${CMAKE_CURRENT_LIST_DIR} /
                     thread_start.cpp LIBS Threads::Threads)
    list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_thread_start)
