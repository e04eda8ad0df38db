#include "perception/stereo/stereo_config.hpp"

#include "perception/config_rows.hpp"

namespace traverse::perception {

namespace {

namespace rows = config_rows;

// In MatcherMethod, MatcherKernel and SubpixelFit order.
constexpr std::string_view kMethods[] = {"block", "sgm"};
constexpr std::string_view kKernels[] = {"scalar", "vector"};
constexpr std::string_view kFits[] = {"none", "parabola", "equiangular"};

// 2 * cap * window^2 <= 2 * 63 * 21^2 = 55566: these ranges keep the SAD costs in 16 bits.
constexpr rcs::Param<MatcherParams> kMatcherParams[] = {
    rcs::param<&MatcherParams::method>("method", kMethods,
                                       "block: SAD block matcher; sgm: census + semi-global "
                                       "matching (docs/stereo.md)"),
    rcs::param<&MatcherParams::min_disparity>("min_disparity", "px", 0, 1024,
                                              "smallest disparity searched"),
    rcs::param<&MatcherParams::num_disparities>("num_disparities", "px", 16, 256,
                                                "disparities searched from min_disparity; "
                                                "multiple of 16"),
    rcs::param<&MatcherParams::window_size>("window_size", "px", 5, 21, "SAD window, odd"),
    rcs::param<&MatcherParams::prefilter_cap>("prefilter_cap", "", 1, 63,
                                              "x-Sobel response clipped to +-cap"),
    rcs::param<&MatcherParams::texture_threshold>("texture_threshold", "", 0, 1'000'000,
                                                  "window sum of |x-Sobel| below which the "
                                                  "pixel has no disparity"),
    rcs::param<&MatcherParams::uniqueness_ratio>("uniqueness_ratio", "%", 0, 100,
                                                 "by which the best cost must beat any "
                                                 "non-neighbouring one"),
    rcs::param<&MatcherParams::lr_max_diff>("lr_max_diff", "px", -1, 256,
                                            "between left and right disparities; -1: no check"),
    rcs::param<&MatcherParams::subpixel>("subpixel", kFits,
                                         "fit through the best cost and its neighbours"),
    rcs::param<&MatcherParams::kernel>("kernel", kKernels,
                                       "vector: 16 disparities per operation; scalar: the "
                                       "reference"),
    rcs::param<&MatcherParams::sgm_p1>("sgm_p1", "", 1, 50,
                                       "sgm: penalty for a 1 px disparity change between "
                                       "neighbours (census costs are 0..24)"),
    rcs::param<&MatcherParams::sgm_p2>("sgm_p2", "", 1, 115,
                                       "sgm: penalty for a larger jump; >= sgm_p1"),
    rcs::param<&MatcherParams::sgm_p2_gradient>("sgm_p2_gradient", "grey", 0, 255,
                                                "sgm: P2 * g / (g + grey step) across edges; "
                                                "0: constant P2"),
    rcs::param<&MatcherParams::sgm_speckle_window>("sgm_speckle_window", "px", 0, 1'000'000,
                                                   "sgm: smaller connected regions are removed; "
                                                   "0: no speckle filter"),
    rcs::param<&MatcherParams::sgm_speckle_range>("sgm_speckle_range", "px", 0, 16,
                                                  "sgm: largest step between neighbours of one "
                                                  "region"),
    rcs::param<&MatcherParams::sgm_paths>("sgm_paths", "", 3, 5,
                                          "sgm: 3 (left, right, top) or 5 (and the two diagonals "
                                          "from above) aggregation paths"),
};

// Rules between fields, reported at the field a reader would change.
bool check_matcher(const MatcherParams& m, const StereoConfig&, const rcs::ConfigTable& t,
                   rcs::ConfigError& error) {
  if (m.num_disparities % 16 != 0) {
    error = t.error_at("num_disparities", "must be a multiple of 16");
    return false;
  }
  if (m.window_size % 2 == 0) {
    error = t.error_at("window_size", "must be odd");
    return false;
  }
  if (m.sgm_p2 < m.sgm_p1) {
    error = t.error_at("sgm_p2", "must not be below sgm_p1");
    return false;
  }
  if (m.sgm_paths != 3 && m.sgm_paths != 5) {
    error = t.error_at("sgm_paths", "must be 3 or 5");
    return false;
  }
  return true;
}

constexpr rcs::Param<MountingPose> kMountParams[] = {
    rows::required<&MountingPose::x_m>("x_m", "m", -5.0, 5.0,
                                       "the left camera in the vehicle frame: forward..."),
    rows::required<&MountingPose::y_m>("y_m", "m", -5.0, 5.0, "...left..."),
    rows::required<&MountingPose::z_m>("z_m", "m", -5.0, 5.0, "...up"),
    rows::degrees<&MountingPose::roll_rad>("roll_deg", -180.0, 180.0, "roll"),
    rows::degrees<&MountingPose::pitch_rad>("pitch_deg", -90.0, 90.0,
                                            "positive tilts the camera down"),
    rows::degrees<&MountingPose::yaw_rad>("yaw_deg", -180.0, 180.0, "yaw"),
};

constexpr rcs::Param<StereoConfig> kRangeParams[] = {
    rcs::param<&StereoConfig::max_range_m>("max_m", "m", 0.5, 200.0,
                                           "points farther than this are dropped"),
};

constexpr rcs::Param<StereoConfig> kCalibrationParams[] = {
    rows::required_text<&StereoConfig::calibration>(
        "file", "OpenCV FileStorage file, relative to the config file"),
};

constexpr rcs::Param<StereoConfig> kOperatorParams[] = {
    rcs::param<&StereoConfig::image_period_s>(
        "image_period_s", "s", 0.05, 60.0,
        "shortest time between two left images for the operator (sp1_*.image)"),
};

constexpr rcs::Section<StereoConfig> kStereoParams[] = {
    rcs::section<&StereoConfig::matcher, check_matcher>("matcher", kMatcherParams),
    rcs::section<&StereoConfig::mount>("mount", kMountParams),
    rcs::section<StereoConfig>("range", kRangeParams),
    rcs::section<StereoConfig>("calibration", kCalibrationParams),
    rcs::section<StereoConfig>("operator", kOperatorParams),
};

}  // namespace

std::span<const rcs::Section<StereoConfig>> stereo_params() {
  return kStereoParams;
}

bool load_stereo_config(const std::string& path, StereoConfig& out, rcs::ConfigError& error) {
  return rcs::load_params(path, stereo_params(), out, error);
}

bool parse_stereo_config(std::string_view text, const std::string& source_name, StereoConfig& out,
                         rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, stereo_params(), out, error);
}

}  // namespace traverse::perception
