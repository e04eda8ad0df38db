# Checks a PFM file written by `traverse stereo`: the grey little-endian header for WIDTH x HEIGHT
# and exactly 4 bytes a pixel after it.
#   cmake -DFILE=path -DWIDTH=w -DHEIGHT=h -P check_pfm.cmake
set(header "Pf\n${WIDTH} ${HEIGHT}\n-1.0\n")
string(LENGTH "${header}" header_length)
file(READ "${FILE}" start LIMIT ${header_length})
if(NOT start STREQUAL header)
  message(FATAL_ERROR "${FILE}: header is '${start}', expected '${header}'")
endif()
file(SIZE "${FILE}" size)
math(EXPR want "${header_length} + 4 * ${WIDTH} * ${HEIGHT}")
if(NOT size EQUAL want)
  message(FATAL_ERROR "${FILE}: ${size} bytes, expected ${want}")
endif()
message("${FILE}: header and size (${size} bytes) are right")
