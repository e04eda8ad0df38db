# The whole SP1 cycle of one eye at 512x384 against the 5 Hz and 15 Hz budgets, and bad-1/bad-2
# of our matcher against StereoBM and StereoSGBM on Aloe, with time ratios (docs/sp1-nodes.md).
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
traverse_add_executable(sp1_cycle_bench SOURCES ${CMAKE_CURRENT_LIST_DIR}/sp1_cycle_bench.cpp
                        LIBS traverse_sp1_rectify traverse_sp1_colour benchmark::benchmark opencv_core opencv_imgproc
                             opencv_calib3d opencv_imgcodecs)
target_compile_definitions(sp1_cycle_bench PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
