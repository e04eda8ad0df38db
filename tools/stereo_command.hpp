// `traverse stereo`: SP1's disparity matcher (paper section 3.1.1; DESIGN.md sections 3 and 10) as
// a tool on an image pair, with OpenCV's StereoBM and StereoGBM on the same input for comparison,
// writing the disparity in Middlebury's PFM format. Host builds only (image files need OpenCV);
// the PFM reader and writer build everywhere. See docs/sp1-nodes.md.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace traverse::tools {

struct StereoCommandOptions {
  std::string left;  // reference image (any format OpenCV reads; colour is turned grey)
  std::string right;
  std::string calib;  // OpenCV stereo calibration: rectify the pair first (perception/stereo)
  std::string out;    // .pfm
  int num_disparities = 64;  // multiple of 16, 16..256
  int block = 9;             // odd correlation window
  // block (or ours): SP1's block matcher; sgm: its semi-global matcher (docs/stereo.md);
  // opencv-bm, opencv-sgbm: OpenCV's on the same pair.
  std::string matcher = "ours";
};

constexpr int kStereoMaxSide = 2048;
constexpr int kStereoMaxDisparities = 256;

// Exit codes: 0 written, 1 bad input (message on err naming the file or option).
int run_stereo_command(const StereoCommandOptions& options, std::ostream& out, std::ostream& err);

// A grey float image, rows top to bottom as in memory (the file stores them bottom to top).
struct PfmImage {
  int width = 0;
  int height = 0;
  double scale = -1.0;  // negative: little-endian; |scale| is the unit
  std::vector<float> pixels;
};

// Writes "Pf\n<w> <h>\n-1.0\n" and the rows bottom to top as little-endian floats, through
// "<path>.tmp" and rename(). False with `error` set on failure.
bool write_pfm(const std::string& path, const PfmImage& image, std::string& error);
// Reads a grey PFM of either byte order back into top-to-bottom rows.
bool read_pfm(const std::string& path, PfmImage& image, std::string& error);

}  // namespace traverse::tools
