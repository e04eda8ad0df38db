# Benchmarks: host only. Each side-by-side comparison prints
#   ratio NAME = X.XX (ours/peer, lower is better)
find_package(benchmark REQUIRED)
file(GLOB bench_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${bench_parts})
  include(${part})
endforeach()
