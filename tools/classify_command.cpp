#include "tools/classify_command.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <ostream>
#include <string>
#include <vector>

#include "firmware_like/msg/map_messages.hpp"
#include "perception/colour_model/colour_classifier.hpp"
#include "perception/colour_model/colour_model_config.hpp"
#include "perception/colour_model/model_set.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include "tools/image_file.hpp"

namespace traverse::tools {

namespace {

namespace p = perception;

// The camera and ground area of config/color_model.toml, so the tool works without a config.
p::ColourModelConfig builtin_config() {
  p::ColourModelConfig c;
  c.camera = p::GroundCamera{
      640, 480, 400.0, 319.5, 239.5, 0.30, 0.0, 0.95, 15.0 * std::numbers::pi / 180.0, 0.0};
  c.area = p::GroundArea{1.5, 2.0, 1.0};
  return c;
}

// The configured camera for another image size of the same shape: pixel centres scale about the
// image's corner (centre of pixel 0 is at 0, the edge at -0.5).
bool fit_camera(p::GroundCamera& camera, int width, int height) {
  if (camera.width == width && camera.height == height)
    return true;
  const double sx = static_cast<double>(width) / camera.width;
  const double sy = static_cast<double>(height) / camera.height;
  if (std::abs(sx - sy) > 1e-3 * sx)
    return false;
  camera.focal_px *= sx;
  camera.cx = (camera.cx + 0.5) * sx - 0.5;
  camera.cy = (camera.cy + 0.5) * sy - 0.5;
  camera.width = width;
  camera.height = height;
  return true;
}

// Every .trvs file of `dir` in name order: a priori models replace the config's, a learned model
// set replaces the learned and background models.
bool load_model_folder(const std::string& dir, p::ModelSet& models, std::string& names,
                       std::ostream& err) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    err << "error: " << dir << ": not a folder of .trvs model files\n";
    return false;
  }
  std::vector<std::string> files;
  // increment(ec), not ++: the range-for's ++ throws on a read error mid-listing.
  for (fs::directory_iterator it(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
    if (it->path().extension() == ".trvs")
      files.push_back(it->path().string());
  if (ec) {
    err << "error: " << dir << ": cannot list: " << ec.message() << "\n";
    return false;
  }
  std::sort(files.begin(), files.end());
  models.prior_count = 0;
  for (const std::string& f : files) {
    p::PriorModel prior;
    const rcs::SavedResult r = p::load_prior_model(f, prior);
    if (r.ok()) {
      if (models.prior_count == p::kMaxPriorModels) {
        err << "error: " << f << ": more than " << p::kMaxPriorModels << " a priori models\n";
        return false;
      }
      models.priors[static_cast<std::size_t>(models.prior_count++)] = prior;
      continue;
    }
    const rcs::SavedResult s = p::load_model_set(f, models);
    if (!s.ok()) {
      // Report the prior reader's reason unless the file is a model set of another kind.
      err << "error: " << (r.error == rcs::SavedError::kWrongKind ? s.what() : r.what()) << "\n";
      return false;
    }
    names += " learned:" + fs::path(f).filename().string();
  }
  return true;
}

}  // namespace

int run_classify_command(const ClassifyCommandOptions& options, std::ostream& out,
                         std::ostream& err) {
  if (options.image.empty() || options.out.empty()) {
    err << "error: --image and --out are required\n";
    return 1;
  }
  if (options.frames < 1 || options.frames > kClassifyMaxFrames) {
    err << "error: --frames " << options.frames << ": must be 1.." << kClassifyMaxFrames << "\n";
    return 1;
  }
  cv::setNumThreads(0);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(options.image, ec)) {
    // Checked first: OpenCV would print its own warning.
    err << "error: " << options.image << ": no such file\n";
    return 1;
  }
  cv::Mat image;
  std::string image_error;
  if (!tools::load_image(options.image, cv::IMREAD_COLOR,
                         std::max(p::kColourMaxImageWidth, p::kColourMaxImageHeight), image,
                         image_error)) {
    err << "error: " << image_error << "\n";
    return 1;
  }
  if (image.cols < p::kReducedWidth || image.rows < p::kReducedHeight ||
      image.cols > p::kColourMaxImageWidth || image.rows > p::kColourMaxImageHeight) {
    err << "error: " << options.image << ": " << image.cols << "x" << image.rows << " is outside "
        << p::kReducedWidth << "x" << p::kReducedHeight << " .. " << p::kColourMaxImageWidth << "x"
        << p::kColourMaxImageHeight << "\n";
    return 1;
  }

  p::ColourModelConfig config = builtin_config();
  if (!options.config.empty()) {
    rcs::ConfigError error;
    if (!p::load_colour_model_config(options.config, config, error)) {
      err << "error: " << error.to_string() << "\n";
      return 1;
    }
  }
  const p::GroundCamera configured = config.camera;
  if (!fit_camera(config.camera, image.cols, image.rows)) {
    err << "error: " << options.image << ": " << image.cols << "x" << image.rows
        << " has another shape than the camera's " << configured.width << "x" << configured.height
        << (options.config.empty() ? std::string() : " (" + options.config + ")") << "\n";
    return 1;
  }
  // One image is not a run: the last run's learned models come only from --models.
  config.saved_models.clear();

  auto classifier = std::make_unique<p::ColourClassifier>(config);
  std::string learned_names;
  if (!options.models.empty()) {
    config.prior_files.clear();
    if (!load_model_folder(options.models, classifier->models(), learned_names, err))
      return 1;
  } else {
    const p::ModelLoadReport report = p::load_configured_models(config, classifier->models());
    if (!report.messages.empty()) {
      for (const std::string& m : report.messages)
        err << "error: " << m << "\n";
      return 1;
    }
  }

  // Driving straight ahead at walking pace: learning is allowed.
  msg::LocalPose pose;
  pose.speed_mps = 1.0;
  pose.valid = 1;
  auto batch = std::make_unique<msg::CostCellBatch>();
  const p::BgrView view{image.data, image.cols, image.rows, static_cast<int>(image.step[0])};
  p::ColourFrameReport report;
  for (int i = 0; i < options.frames; ++i) {
    report = classifier->process(view, pose, false, i * 200'000'000LL, *batch);
    if (!report.ok) {
      err << "error: " << options.image << ": the classifier refused the image\n";
      return 1;
    }
  }

  // Counts on the 128 x 96 image: background as the classifier labels it (P_t below the
  // threshold), ground above it, undecided exactly at it (colours no model has seen).
  const float threshold = config.background_threshold;
  int ground = 0, background = 0, undecided = 0;
  for (float pt : classifier->probabilities()) {
    if (pt < threshold)
      ++background;
    else if (pt > threshold)
      ++ground;
    else
      ++undecided;
  }

  // Overlay: half the image, half a tint from red (P_ground 0, cost 250) to green (P_ground 1).
  std::vector<int> col_block(static_cast<std::size_t>(image.cols));
  std::vector<int> row_block(static_cast<std::size_t>(image.rows));
  for (int i = 0; i < p::kReducedWidth; ++i)
    for (int x = p::reduced_block_start(i, image.cols, p::kReducedWidth);
         x < p::reduced_block_start(i + 1, image.cols, p::kReducedWidth); ++x)
      col_block[static_cast<std::size_t>(x)] = i;
  for (int i = 0; i < p::kReducedHeight; ++i)
    for (int y = p::reduced_block_start(i, image.rows, p::kReducedHeight);
         y < p::reduced_block_start(i + 1, image.rows, p::kReducedHeight); ++y)
      row_block[static_cast<std::size_t>(y)] = i;
  cv::Mat overlay(image.rows, image.cols, CV_8UC3);
  for (int y = 0; y < image.rows; ++y) {
    const std::uint8_t* src = image.ptr<std::uint8_t>(y);
    std::uint8_t* dst = overlay.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.cols; ++x) {
      const float pt = classifier->probabilities()[static_cast<std::size_t>(
          row_block[static_cast<std::size_t>(y)] * p::kReducedWidth +
          col_block[static_cast<std::size_t>(x)])];
      const float tint[3] = {0.0F, 255.0F * pt, 255.0F * (1.0F - pt)};
      for (int c = 0; c < 3; ++c)
        dst[3 * x + c] =
            static_cast<std::uint8_t>(std::lround(0.5F * src[3 * x + c] + 0.5F * tint[c]));
    }
  }
  if (classifier->trapezoid_valid()) {
    std::vector<cv::Point> corners;
    for (const p::PixelPoint& c : classifier->trapezoid_corners())
      corners.emplace_back(static_cast<int>(std::lround(c.u)), static_cast<int>(std::lround(c.v)));
    cv::polylines(overlay, corners, true, cv::Scalar(255, 255, 255), 1, cv::LINE_8);
  }
  bool written = false;
  try {
    written = cv::imwrite(options.out, overlay);
  } catch (const cv::Exception&) {
    written = false;  // e.g. an extension OpenCV has no writer for
  }
  if (!written) {
    err << "error: " << options.out << ": cannot write the overlay (folder missing or not .png?)\n";
    return 1;
  }

  const p::ModelSet& models = classifier->models();
  std::string priors;
  for (int i = 0; i < models.prior_count; ++i) {
    const p::PriorModel& m = models.priors[static_cast<std::size_t>(i)];
    priors += std::string(i == 0 ? "" : ",") + m.name.data() +
              (m.model_class == p::ModelClass::kGround ? "(ground)" : "(obstacle)");
  }
  out << options.out << ": " << image.cols << "x" << image.rows << " classified at "
      << p::kReducedWidth << "x" << p::kReducedHeight << ": ground " << ground << ", background "
      << background << ", undecided " << undecided << " of " << p::kReducedPixels
      << " pixels; models: " << models.ground_count << " learned" << learned_names << ", priors "
      << (priors.empty() ? std::string("none") : priors) << "; " << options.frames
      << (options.frames == 1 ? " frame" : " frames") << ", last " << p::to_string(report.update)
      << "\n";
  return 0;
}

}  // namespace traverse::tools
