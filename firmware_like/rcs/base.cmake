# Types every part shares: time, message type descriptors, channel specs, the periodic interface.
traverse_add_library(traverse_rcs_base)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_base)
