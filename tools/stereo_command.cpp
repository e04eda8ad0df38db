#include "tools/stereo_command.hpp"

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>

#include "perception/stereo/disparity_matcher.hpp"
#include "perception/stereo/sgm_matcher.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "perception/stereo/stereo_rectifier.hpp"
#include "tools/image_file.hpp"

namespace traverse::tools {

namespace {

constexpr float kInvalid = std::numeric_limits<float>::infinity();

float swap_bytes(float v) {
  std::uint32_t u = std::bit_cast<std::uint32_t>(v);
  u = (u >> 24) | ((u >> 8) & 0xFF00u) | ((u << 8) & 0xFF0000u) | (u << 24);
  return std::bit_cast<float>(u);
}

}  // namespace

bool write_pfm(const std::string& path, const PfmImage& image, std::string& error) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    error = path + ": image size and pixel count disagree";
    return false;
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) {
      error = tmp + ": " + std::strerror(errno);
      return false;
    }
    f << "Pf\n" << image.width << ' ' << image.height << "\n-1.0\n";
    std::vector<float> row(static_cast<std::size_t>(image.width));
    for (int y = image.height - 1; y >= 0; --y) {
      const float* src = image.pixels.data() + static_cast<std::size_t>(y) * image.width;
      for (int x = 0; x < image.width; ++x)
        row[static_cast<std::size_t>(x)] =
            std::endian::native == std::endian::little ? src[x] : swap_bytes(src[x]);
      f.write(reinterpret_cast<const char*>(row.data()),
              static_cast<std::streamsize>(row.size() * sizeof(float)));
    }
    if (!f.flush()) {
      error = tmp + ": write failed";
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

bool read_pfm(const std::string& path, PfmImage& image, std::string& error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  std::string magic;
  int width = 0, height = 0;
  double scale = 0.0;
  if (!(f >> magic >> width >> height >> scale) || magic != "Pf") {
    error = path + ": not a grey PFM (\"Pf\" header)";
    return false;
  }
  f.get();  // the single whitespace before the raster
  if (width <= 0 || height <= 0 || width > 65536 || height > 65536 || scale == 0.0) {
    error = path + ": bad PFM size or scale";
    return false;
  }
  image.width = width;
  image.height = height;
  image.scale = scale;
  image.pixels.assign(static_cast<std::size_t>(width) * height, 0.0f);
  const bool little = scale < 0.0;
  for (int y = height - 1; y >= 0; --y) {
    float* dst = image.pixels.data() + static_cast<std::size_t>(y) * width;
    if (!f.read(reinterpret_cast<char*>(dst),
                static_cast<std::streamsize>(width * sizeof(float)))) {
      error = path + ": truncated raster";
      return false;
    }
    if (little != (std::endian::native == std::endian::little))
      for (int x = 0; x < width; ++x)
        dst[x] = swap_bytes(dst[x]);
  }
  return true;
}

namespace {

bool load_grey(const std::string& path, cv::Mat& out, std::ostream& err) {
  if (path.empty()) {
    err << "error: --left and --right are required\n";
    return false;
  }
  std::string image_error;
  if (!tools::load_image(path, cv::IMREAD_GRAYSCALE, kStereoMaxSide, out, image_error)) {
    err << "error: " << image_error << "\n";
    return false;
  }
  return true;
}

// OpenCV's fixed-point output (value / 16; invalid below min disparity) as float pixels.
void from_opencv(const cv::Mat& disparity, PfmImage& image) {
  for (int y = 0; y < disparity.rows; ++y) {
    const auto* row = disparity.ptr<std::int16_t>(y);
    for (int x = 0; x < disparity.cols; ++x)
      image.pixels[static_cast<std::size_t>(y) * disparity.cols + x] =
          row[x] < 0 ? kInvalid : static_cast<float>(row[x]) / 16.0f;
  }
}

}  // namespace

int run_stereo_command(const StereoCommandOptions& options, std::ostream& out, std::ostream& err) {
  namespace p = perception;
  if (options.out.empty()) {
    err << "error: --out is required\n";
    return 1;
  }
  if (options.num_disparities < 16 || options.num_disparities > kStereoMaxDisparities ||
      options.num_disparities % 16 != 0) {
    err << "error: --num-disp " << options.num_disparities << ": must be a multiple of 16, 16.."
        << kStereoMaxDisparities << "\n";
    return 1;
  }
  const bool ours = options.matcher == "ours" || options.matcher == "block";
  const bool sgm = options.matcher == "sgm";
  if (!ours && !sgm && options.matcher != "opencv-bm" && options.matcher != "opencv-sgbm") {
    err << "error: --matcher " << options.matcher
        << ": must be block (or ours), sgm, opencv-bm or opencv-sgbm\n";
    return 1;
  }
  cv::setNumThreads(0);
  cv::Mat left, right;
  if (!load_grey(options.left, left, err) || !load_grey(options.right, right, err))
    return 1;
  if (left.size() != right.size()) {
    err << "error: " << options.right << ": " << right.cols << "x" << right.rows
        << " differs from the left image's " << left.cols << "x" << left.rows << "\n";
    return 1;
  }
  if (!options.calib.empty()) {
    p::StereoRectifier rectifier;
    std::string why;
    if (!rectifier.open(options.calib, p::RectifierOptions{}, why)) {
      err << "error: " << why << "\n";
      return 1;
    }
    if (!rectifier.rectify(
            {left.data, left.cols, left.rows, static_cast<int>(left.step[0]), 1},
            {right.data, right.cols, right.rows, static_cast<int>(right.step[0]), 1})) {
      err << "error: " << options.left << ": " << left.cols << "x" << left.rows
          << " does not match the calibration's " << rectifier.width() << "x" << rectifier.height()
          << " (" << options.calib << ")\n";
      return 1;
    }
    const p::GreyView l = rectifier.left_grey(), r = rectifier.right_grey();
    left = cv::Mat(l.height, l.width, CV_8UC1, const_cast<std::uint8_t*>(l.data),
                   static_cast<std::size_t>(l.stride))
               .clone();
    right = cv::Mat(r.height, r.width, CV_8UC1, const_cast<std::uint8_t*>(r.data),
                    static_cast<std::size_t>(r.stride))
                .clone();
  }

  PfmImage image;
  image.width = left.cols;
  image.height = left.rows;
  image.pixels.assign(static_cast<std::size_t>(left.cols) * left.rows, kInvalid);
  if (ours || sgm) {
    p::MatcherParams params;
    params.num_disparities = options.num_disparities;
    params.window_size = options.block;
    if (sgm) {  // as SP1 runs it with [matcher] method = "sgm" (docs/stereo.md)
      params.method = p::MatcherMethod::kSemiGlobal;
      params.subpixel = p::SubpixelFit::kParabola;
    }
    if (const char* why = p::check_matcher_params(params)) {
      err << "error: --block/--num-disp: " << why << "\n";
      return 1;
    }
    std::vector<std::int16_t> disparity(image.pixels.size());
    const p::GreyView l{left.data, left.cols, left.rows, static_cast<int>(left.step[0])};
    const p::GreyView r{right.data, right.cols, right.rows, static_cast<int>(right.step[0])};
    const p::DisparityView d{disparity.data(), left.cols, left.rows, left.cols};
    if (sgm) {
      p::SgmMatcher matcher(left.cols, left.rows, params);
      if (!matcher.ready()) {
        err << "error: " << options.left << ": " << matcher.why() << "\n";
        return 1;
      }
      matcher.match(l, r, d);
    } else {
      p::DisparityMatcher matcher(left.cols, left.rows, params);
      if (!matcher.ready()) {
        err << "error: " << options.left << ": " << matcher.why() << "\n";
        return 1;
      }
      matcher.match(l, r, d);
    }
    for (std::size_t i = 0; i < disparity.size(); ++i)
      image.pixels[i] = disparity[i] == p::kInvalidDisparity
                            ? kInvalid
                            : static_cast<float>(disparity[i]) / p::kDisparityScale;
  } else {
    if (options.block < 5 || options.block % 2 == 0 || options.block > 255) {
      err << "error: --block " << options.block << ": must be odd, 5..255\n";
      return 1;
    }
    cv::Mat disparity;
    if (options.matcher == "opencv-bm") {
      cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(options.num_disparities, options.block);
      bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);
      bm->setPreFilterCap(31);
      bm->setTextureThreshold(10);
      bm->setUniquenessRatio(15);
      bm->setDisp12MaxDiff(1);
      bm->compute(left, right, disparity);
    } else {
      const int area = options.block * options.block;
      cv::Ptr<cv::StereoSGBM> sgbm =
          cv::StereoSGBM::create(0, options.num_disparities, options.block, 8 * area, 32 * area, 1,
                                 31, 15, 0, 0, cv::StereoSGBM::MODE_SGBM);
      sgbm->compute(left, right, disparity);
    }
    from_opencv(disparity, image);
  }
  std::size_t valid = 0;
  for (float v : image.pixels)
    valid += std::isfinite(v) ? 1 : 0;
  std::string error;
  if (!write_pfm(options.out, image, error)) {
    err << "error: " << error << "\n";
    return 1;
  }
  out << options.out << ": Pf " << image.width << "x" << image.height << ", matcher "
      << options.matcher << ", " << options.num_disparities << " disparities, block "
      << options.block << ", valid " << valid << " of " << image.pixels.size() << " pixels\n";
  return 0;
}

}  // namespace traverse::tools
