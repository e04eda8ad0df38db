# The service manager's readiness and watchdog notifications (sd_notify.hpp): the vehicle image
# under systemd.
traverse_add_library(traverse_rcs_sd_notify SOURCES ${CMAKE_CURRENT_LIST_DIR}/sd_notify.cpp
                     LIBS traverse_rcs_base)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_sd_notify)
