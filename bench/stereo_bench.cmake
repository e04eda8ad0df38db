# SP1 stereo matcher (ours, vector and scalar kernels) against OpenCV's StereoBM and StereoSGBM on
# the same 512x384 pair; prints time ratios, bad-1/bad-2 on Aloe and on simulator frames, and the
# heap allocations per call of each (docs/stereo.md).
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
traverse_add_executable(stereo_bench SOURCES ${CMAKE_CURRENT_LIST_DIR}/stereo_bench.cpp
                        LIBS traverse_stereo_matcher traverse_sim_camera traverse_sim_course
                             traverse_sim_world benchmark::benchmark opencv_core
                             opencv_imgproc opencv_calib3d opencv_imgcodecs)
target_compile_definitions(stereo_bench PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Allocation counts come from the tests' allocation guard (it replaces malloc and operator new).
if(TARGET traverse_test_support)
  target_link_libraries(stereo_bench PRIVATE traverse_test_support)
  target_compile_definitions(stereo_bench PRIVATE TRAVERSE_COUNT_ALLOCATIONS=1)
endif()
