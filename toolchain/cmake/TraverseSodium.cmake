# libsodium (operator command MACs, docs/security.md) as the imported target traverse::sodium.
# The static library is linked, as for GeographicLib, so the boards need no shared libsodium at run
# time; cross builds find the one setup.sh unpacked under /opt/traverse-cross/<triple>.
if(NOT TARGET traverse::sodium)
  find_path(TRAVERSE_SODIUM_INCLUDE sodium.h REQUIRED)
  find_library(TRAVERSE_SODIUM_LIBRARY NAMES libsodium.a REQUIRED)
  add_library(traverse::sodium STATIC IMPORTED GLOBAL)
  set_target_properties(traverse::sodium PROPERTIES
    IMPORTED_LOCATION ${TRAVERSE_SODIUM_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${TRAVERSE_SODIUM_INCLUDE}
    INTERFACE_LINK_LIBRARIES Threads::Threads)
endif()
