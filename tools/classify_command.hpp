// `traverse classify`: SP1's colour-model classifier (paper section 3.1.2; DESIGN.md sections 3
// and 10) as a tool on one image: the ground models learn from the ground trapezoid, the
// background from above the horizon, and the fused P_ground of the 128 x 96 image is drawn over
// the image (ground green, cost red) with the trapezoid outlined. Host builds only (image files
// need OpenCV). See docs/color-model.md.
#pragma once

#include <iosfwd>
#include <string>

namespace traverse::tools {

struct ClassifyCommandOptions {
  std::string image;   // BGR image (any format OpenCV reads), at least 128 x 96
  std::string config;  // color_model.toml; empty: the built-in camera of config/color_model.toml
  std::string models;  // folder of .trvs files: a priori models (and a learned model set)
  std::string out;     // .png overlay
  int frames = 1;      // the same image this many times (background resampled from labels)
};

constexpr int kClassifyMaxFrames = 100;

// Exit codes: 0 written, 1 bad input (message on err naming the file or option).
int run_classify_command(const ClassifyCommandOptions& options, std::ostream& out,
                         std::ostream& err);

}  // namespace traverse::tools
