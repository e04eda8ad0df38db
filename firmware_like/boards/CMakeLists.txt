# The executables: which nodes run in which process, composed from a config file.
traverse_add_library(traverse_boards
  SOURCES demo_nodes.cpp demo_board.cpp demo_command.cpp hierarchy_table.cpp
  LIBS traverse_rcs traverse_msg)

# `traverse`: the one program with subcommands (today: demo, watch).
traverse_add_executable(traverse SOURCES traverse_main.cpp LIBS traverse_boards)
