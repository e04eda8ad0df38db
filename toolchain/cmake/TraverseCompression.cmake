# zstd and lz4 (the recorder's chunk compression, docs/recording.md) as the imported targets
# traverse::zstd and traverse::lz4. The static libraries are linked, as for libsodium, so the boards
# need no shared library at run time; cross builds find the ones setup.sh unpacked under
# /opt/traverse-cross/<triple>.
if(NOT TARGET traverse::zstd)
  find_path(TRAVERSE_ZSTD_INCLUDE zstd.h REQUIRED)
  find_library(TRAVERSE_ZSTD_LIBRARY NAMES libzstd.a REQUIRED)
  add_library(traverse::zstd STATIC IMPORTED GLOBAL)
  set_target_properties(traverse::zstd PROPERTIES
    IMPORTED_LOCATION ${TRAVERSE_ZSTD_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${TRAVERSE_ZSTD_INCLUDE}
    INTERFACE_LINK_LIBRARIES Threads::Threads)
endif()
if(NOT TARGET traverse::lz4)
  find_path(TRAVERSE_LZ4_INCLUDE lz4frame.h REQUIRED)
  find_library(TRAVERSE_LZ4_LIBRARY NAMES liblz4.a REQUIRED)
  add_library(traverse::lz4 STATIC IMPORTED GLOBAL)
  set_target_properties(traverse::lz4 PROPERTIES
    IMPORTED_LOCATION ${TRAVERSE_LZ4_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${TRAVERSE_LZ4_INCLUDE})
endif()
