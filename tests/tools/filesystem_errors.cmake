# `traverse run` against filesystem errors at start-up (issue 29 item 3): the throwing
# std::filesystem::exists ended the program (exit 134, an uncaught filesystem_error) on a symlink
# loop. Each case must exit normally with one line naming the path and the reason.
#   cmake -DPROGRAM=traverse -DCONFIG=config_dir -DWORK=scratch_dir -P filesystem_errors.cmake
# EACCES (a state folder that may not be searched) cannot be produced by permissions here: the
# tests run as root, which bypasses them. The error_code paths taken are the same as for ELOOP.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(expect_run name exit_code pattern config out)
  execute_process(COMMAND ${PROGRAM} run --config ${config} --course smoke --out ${out} --runs 1
                          --quiet
                  RESULT_VARIABLE code OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr
                  TIMEOUT 600)
  message("${name}: exit ${code}\n${stdout}${stderr}")  # stdout first, then stderr
  if(NOT "${code}" STREQUAL "${exit_code}")
    message(FATAL_ERROR "${name}: expected exit ${exit_code}, got '${code}'")
  endif()
  if(NOT "${stdout}${stderr}" MATCHES "${pattern}")
    message(FATAL_ERROR "${name}: output does not match: ${pattern}")
  endif()
endfunction()

# 1. The simulator's camera file in the config folder is a symlink loop.
file(COPY ${CONFIG}/ DESTINATION ${WORK}/config)
file(REMOVE ${WORK}/config/sim_cameras.toml)
file(CREATE_LINK sim_cameras.toml ${WORK}/config/sim_cameras.toml SYMBOLIC)
expect_run(camera_file_loop 1
           "config/sim_cameras.toml: cannot check: Too many levels of symbolic links"
           ${WORK}/config ${WORK}/out1)
file(REMOVE ${WORK}/config/sim_cameras.toml)
file(COPY ${CONFIG}/sim_cameras.toml DESTINATION ${WORK}/config)

# 2. The state folder itself is a symlink loop: start-up refuses it.
file(MAKE_DIRECTORY ${WORK}/out2/smoke)
file(CREATE_LINK state ${WORK}/out2/smoke/state SYMBOLIC)
expect_run(state_folder_loop 1 "smoke/state: cannot create: Too many levels of symbolic links"
           ${WORK}/config ${WORK}/out2)

# 3. The remembered route in the state folder is a symlink loop: a warning, then the run goes on
#    without it (like a damaged route file) and reaches the goal.
file(MAKE_DIRECTORY ${WORK}/out3/smoke/state)
file(CREATE_LINK route.trvs ${WORK}/out3/smoke/state/route.trvs SYMBOLIC)
expect_run(route_file_loop 0
           "smoke run 1: reached the goal.*warning: [^\n]*state/route.trvs: cannot check: Too many levels of symbolic links \\(planning without the remembered route\\)"
           ${WORK}/config ${WORK}/out3)
