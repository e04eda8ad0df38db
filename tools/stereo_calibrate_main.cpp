// traverse_stereo_calibrate: the old command line of `traverse calibrate stereo`
// (tools/stereo_calibrate_command.hpp; docs/stereo.md), kept so scripts that call it still work.
//
//   traverse_stereo_calibrate OUT.yml COLS ROWS SQUARE IMAGE_LIST.xml
//
// is `traverse calibrate stereo --out OUT.yml --board-cols COLS --board-rows ROWS
// --square SQUARE --list IMAGE_LIST.xml`, with the same output.
#include <cstdlib>
#include <iostream>
#include <string>

#include "tools/stereo_calibrate_command.hpp"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::cerr << "usage: traverse_stereo_calibrate OUT.yml COLS ROWS SQUARE IMAGE_LIST.xml\n"
                 "(the same as: traverse calibrate stereo --out OUT.yml --board-cols COLS "
                 "--board-rows ROWS --square SQUARE --list IMAGE_LIST.xml)\n";
    return 1;
  }
  traverse::tools::StereoCalibrateOptions options;
  options.out = argv[1];
  char* end = nullptr;
  options.cols = static_cast<int>(std::strtol(argv[2], &end, 10));
  const bool cols_ok = *end == '\0';
  options.rows = static_cast<int>(std::strtol(argv[3], &end, 10));
  const bool rows_ok = *end == '\0';
  options.square = std::strtod(argv[4], &end);
  const bool square_ok = *end == '\0';
  options.list = argv[5];
  if (!cols_ok || !rows_ok || !square_ok || options.cols < 2 || options.rows < 2 ||
      !(options.square > 0.0)) {
    std::cerr << "error: COLS and ROWS must be integers >= 2 and SQUARE a number > 0\n";
    return 1;
  }
  return traverse::tools::run_stereo_calibrate_command(options, std::cout, std::cerr);
}
