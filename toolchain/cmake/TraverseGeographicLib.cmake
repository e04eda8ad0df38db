# GeographicLib (UTM conversion, DESIGN.md section 6) as the imported target traverse::geographiclib.
# The static library is linked everywhere, so the boards need no shared GeographicLib at run time;
# cross builds find the one setup.sh unpacked under /opt/traverse-cross/<triple>.
if(NOT TARGET traverse::geographiclib)
  find_path(TRAVERSE_GEOGRAPHICLIB_INCLUDE GeographicLib/UTMUPS.hpp REQUIRED)
  find_library(TRAVERSE_GEOGRAPHICLIB_LIBRARY NAMES libGeographicLib.a REQUIRED)
  add_library(traverse::geographiclib STATIC IMPORTED GLOBAL)
  set_target_properties(traverse::geographiclib PROPERTIES
    IMPORTED_LOCATION ${TRAVERSE_GEOGRAPHICLIB_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${TRAVERSE_GEOGRAPHICLIB_INCLUDE})
endif()
