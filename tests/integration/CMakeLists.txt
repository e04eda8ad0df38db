# Whole-system tests (DESIGN.md section 10): the controller board against the simulator in
# lockstep on a short course. Host only (the simulator).
traverse_add_test(closed_loop_test SOURCES closed_loop_test.cpp LIBS traverse_closed_loop
                  traverse_run_command traverse_terrain_learning
                  LABELS integration TIMEOUT 1200)
target_compile_definitions(closed_loop_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The main job as a user runs it: a bad course name exits 1 and names the file.
traverse_add_program_test(traverse_run_missing_course TARGET traverse EXIT 1
  ARGS run --course no_such_course --runs 1 --config ${PROJECT_SOURCE_DIR}/config
  OUTPUT "no_such_course.toml")
traverse_add_program_test(traverse_run_help TARGET traverse EXIT 0 ARGS run --help
  OUTPUT "--baseline")
traverse_add_program_test(traverse_run_bad_seeds TARGET traverse EXIT 1
  ARGS run --course smoke --seeds 0 --config ${PROJECT_SOURCE_DIR}/config
  OUTPUT "--seeds 0: 1 to 20")
