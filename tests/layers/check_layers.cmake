# The dependency rule of DESIGN.md section 2 and docs/architecture.md, checked on the #include
# lines of every source file under ROOT: fails, listing each offending line, when a layer points
# the wrong way. Usage: cmake -DROOT=<source tree> -P check_layers.cmake
cmake_minimum_required(VERSION 3.25)
if(NOT ROOT)
  message(FATAL_ERROR "check_layers: pass -DROOT=<source tree>")
endif()

# The module folders of the hierarchy: thin nodes that may bind to channels. Every other folder
# under perception/, mapping/ and planning/ is an algorithm library that knows no channels.
# mapping/world_model holds what the WM1 and WM2 nodes share (the layer publisher) and is node-side.
set(node_folders perception/sp1 perception/sp2 perception/spc mapping/pose mapping/wm1 mapping/wm2
    mapping/world_model planning/bg0_comms planning/bg1_follower planning/bg2_planner
    planning/bg2_supervisor planning/bg2_operator)

set(violations "")
# check(FOLDER PATTERN WHY): every include in FOLDER matching PATTERN is a violation.
function(check folder pattern why)
  file(GLOB_RECURSE files ${ROOT}/${folder}/*.hpp ${ROOT}/${folder}/*.cpp ${ROOT}/${folder}/*.h)
  foreach(file ${files})
    file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include")
    foreach(line ${lines})
      if(line MATCHES "${pattern}")
        file(RELATIVE_PATH rel ${ROOT} ${file})
        list(APPEND violations "${rel}: ${line}  (${why})")
      endif()
    endforeach()
  endforeach()
  set(violations "${violations}" PARENT_SCOPE)
endfunction()

# 1. The kernel and the message catalog depend on nothing else of ours.
check(firmware_like/rcs "#include \"(drivers|perception|mapping|planning|sim|tools|ocu|tests|bench|firmware_like/boards|firmware_like/msg)/" "rcs depends on nothing of ours")
check(firmware_like/msg "#include \"(drivers|perception|mapping|planning|sim|tools|ocu|tests|bench|firmware_like/boards)/" "msg depends on rcs only")
# The recorder (docs/recording.md) runs on the boards: the kernel and the catalog only, no OpenCV.
check(firmware_like/record "#include \"(drivers|perception|mapping|planning|sim|tools|ocu|tests|bench|firmware_like/boards)/" "the recorder depends on rcs and msg only")
check(firmware_like/record "#include <opencv2/" "no OpenCV in the recorder")
# 2. The vehicle images know nothing of the simulator, the tools, the OCU, the tests or OpenCV.
check(firmware_like/boards "#include \"(sim|tools|ocu|tests|bench)/" "boards are vehicle images")
check(firmware_like/boards "#include <opencv2/" "no OpenCV on the boards")
# 3. Drivers, perception, mapping and planning point down only.
foreach(folder drivers perception mapping planning)
  check(${folder} "#include \"(sim|tools|ocu|tests|bench|firmware_like/boards)/" "${folder} is below the images and the host harness")
endforeach()
check(drivers "#include \"(perception|mapping|planning)/" "drivers are below the algorithms")
# Perception may use mapping/grid's containers (SP2 keeps its models on a scrolling grid), nothing
# else of mapping's, and nothing of planning's.
check(perception "#include \"(planning/|mapping/[^g])" "perception is below mapping and planning")
check(mapping "#include \"planning/" "mapping is below planning")
check(mapping "#include <opencv2/" "OpenCV stays in perception, camera drivers, sim and tools")
check(planning "#include <opencv2/" "OpenCV stays in perception, camera drivers, sim and tools")
# 4. Algorithm libraries know no channels, nodes or executive.
foreach(area perception mapping planning)
  file(GLOB subfolders LIST_DIRECTORIES true ${ROOT}/${area}/*)
  foreach(sub ${subfolders})
    if(NOT IS_DIRECTORY ${sub})
      continue()
    endif()
    file(RELATIVE_PATH rel ${ROOT} ${sub})
    if(rel IN_LIST node_folders)
      continue()
    endif()
    check(${rel} "#include \"firmware_like/rcs/(channel|channel_store|node|executive|periodic|shm_segment)\\.hpp\"" "algorithm libraries know no channels or nodes")
  endforeach()
endforeach()
# 5. No simulator switch in the vehicle images' tree.
file(GLOB_RECURSE firmware_files ${ROOT}/firmware_like/*)
foreach(file ${firmware_files})
  file(STRINGS ${file} hits REGEX "TRAVERSE_SIM[^_A-Z]|TRAVERSE_SIM$")
  if(hits)
    file(RELATIVE_PATH rel ${ROOT} ${file})
    list(APPEND violations "${rel}: mentions TRAVERSE_SIM (no simulator switch under firmware_like)")
  endif()
endforeach()

list(LENGTH violations count)
if(count GREATER 0)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "layers: ${count} include(s) point the wrong way:\n  ${text}")
endif()
message(STATUS "layers: every include points the way DESIGN.md section 2 allows")
