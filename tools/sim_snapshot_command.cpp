#include "tools/sim_snapshot_command.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <ostream>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/camera/calibration_writer.hpp"
#include "sim/camera/camera_rig.hpp"
#include "sim/camera/stereo_renderer.hpp"
#include "sim/course/course.hpp"
#include "sim/vehicle/vehicle_model.hpp"
#include "sim/vehicle/vehicle_params.hpp"
#include "sim/world/true_cost_export.hpp"
#include "sim/world/world.hpp"
#include "sim/world/world_builder.hpp"
#include "tools/stereo_command.hpp"

namespace traverse::tools {

namespace {

namespace fs = std::filesystem;
using sim::PixelLabel;
using sim::Rgb;

constexpr const char* kSideNames[2] = {"left", "right"};
// The overhead picture's longest side; finer than this only repeats the 0.1 m grid's nodes.
constexpr double kOverheadMaxPixels = 800.0;
// Smallest files (the docs keep some): the pictures are written once, so time does not matter.
const std::vector<int> kPngParams = {cv::IMWRITE_PNG_COMPRESSION, 9};

// Label colours: ground materials near their rendered colour but pushed apart, objects loud.
struct LabelColour {
  PixelLabel label;
  Rgb rgb;
};
constexpr LabelColour kLabelColours[] = {
    {PixelLabel::kShortGrass, {60, 160, 50}}, {PixelLabel::kTallGrass, {200, 210, 60}},
    {PixelLabel::kDirtRoad, {160, 120, 80}},  {PixelLabel::kMulchPath, {110, 55, 25}},
    {PixelLabel::kLimePath, {245, 245, 245}}, {PixelLabel::kMud, {120, 70, 160}},
    {PixelLabel::kTrunk, {230, 20, 20}},      {PixelLabel::kCanopy, {0, 90, 0}},
    {PixelLabel::kBush, {0, 190, 160}},       {PixelLabel::kRock, {130, 130, 130}},
    {PixelLabel::kFence, {255, 140, 0}},      {PixelLabel::kSky, {120, 180, 255}},
};

std::array<Rgb, 256> label_palette() {
  std::array<Rgb, 256> palette{};
  for (const LabelColour& c : kLabelColours)
    palette[static_cast<std::size_t>(c.label)] = c.rgb;
  return palette;
}

void put_be32(std::string& s, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    s.push_back(static_cast<char>((v >> shift) & 0xFFu));
}

void put_chunk(std::ofstream& f, const char* type, const std::string& data) {
  std::string chunk;
  put_be32(chunk, static_cast<std::uint32_t>(data.size()));
  chunk.append(type, 4);
  chunk += data;
  const auto* typed = reinterpret_cast<const Bytef*>(chunk.data() + 4);
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), typed, static_cast<uInt>(data.size() + 4));
  put_be32(chunk, static_cast<std::uint32_t>(crc));
  f.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
}

// An 8-bit palette PNG (colour type 3): the pixel values are the labels themselves, and any
// viewer shows the palette's colours. OpenCV writes no palette PNGs, so this is by hand.
bool write_indexed_png(const std::string& path, int width, int height, const std::uint8_t* index,
                       const std::array<Rgb, 256>& palette, std::string& error) {
  std::vector<Bytef> raw;
  raw.reserve(static_cast<std::size_t>(width + 1) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);  // filter: none
    const std::uint8_t* row = index + static_cast<std::ptrdiff_t>(y) * width;
    raw.insert(raw.end(), row, row + width);
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<Bytef> packed(packed_size);
  if (compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), 9) !=
      Z_OK) {
    error = path + ": compression failed";
    return false;
  }
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  f.write("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(width));
  put_be32(ihdr, static_cast<std::uint32_t>(height));
  ihdr += std::string("\x08\x03\x00\x00\x00", 5);  // 8 bits, palette, deflate, no interlace
  put_chunk(f, "IHDR", ihdr);
  std::string plte;
  for (const Rgb& c : palette) {
    plte.push_back(static_cast<char>(c.r));
    plte.push_back(static_cast<char>(c.g));
    plte.push_back(static_cast<char>(c.b));
  }
  put_chunk(f, "PLTE", plte);
  put_chunk(f, "IDAT", std::string(reinterpret_cast<const char*>(packed.data()), packed_size));
  put_chunk(f, "IEND", "");
  if (!f.flush()) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

bool write_bgr_png(const std::string& path, const drivers::camera::Image& image,
                   std::string& error) {
  const cv::Mat mat(image.height, image.width, CV_8UC3, image.data,
                    static_cast<std::size_t>(image.stride));
  bool ok = false;
  try {
    ok = cv::imwrite(path, mat, kPngParams);
  } catch (const cv::Exception& e) {
    error = path + ": " + e.what();
    return false;
  }
  if (!ok)
    error = path + ": cannot write the PNG";
  return ok;
}

// Where the vehicle is at `t_s` with no controller: on the straight line from the start towards
// the goal at the nominal speed, stopping at the goal; heading the start yaw at t = 0, else
// towards the goal. The terrain sets z, pitch and roll (VehicleModel's contact points).
sim::VehiclePose pose_at(const sim::Course& course, const sim::World& world, double t_s) {
  const double dx = course.goal_x - course.start_x;
  const double dy = course.goal_y - course.start_y;
  const double length = std::hypot(dx, dy);
  const double along = std::min(kSnapshotSpeedMps * t_s, length);
  double x = course.start_x, y = course.start_y, yaw = course.start_yaw_rad;
  if (t_s > 0.0 && length > 0.0) {
    x += dx / length * along;
    y += dy / length * along;
    yaw = std::atan2(dy, dx);
  }
  sim::VehicleModel model;
  model.reset(sim::VehicleParams{}, world, x, y, yaw);
  const sim::VehicleState& s = model.state();
  return {s.x, s.y, s.z, s.yaw, s.pitch, s.roll};
}

// A ramp with more room at the cheap end (sqrt), so that a free path (0) stands out from grass
// (10): pale 0 -> green 31 -> yellow 122 -> red 250; lethal and unknown near-black.
cv::Vec3b cost_colour(std::uint8_t cost) {
  if (cost >= 251)
    return {25, 25, 25};
  struct Stop {
    double t;
    double b, g, r;
  };
  constexpr Stop kStops[] = {
      {0.0, 225, 240, 240}, {0.35, 40, 170, 60}, {0.7, 50, 210, 230}, {1.0, 30, 40, 200}};
  const double t = std::sqrt(static_cast<double>(cost) / 250.0);
  std::size_t i = 0;
  while (i + 2 < std::size(kStops) && t > kStops[i + 1].t)
    ++i;
  const Stop& a = kStops[i];
  const Stop& b = kStops[i + 1];
  const double f = std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0);
  const auto mix = [f](double x, double y) {
    return static_cast<std::uint8_t>(std::lround(x + (y - x) * f));
  };
  return {mix(a.b, b.b), mix(a.g, b.g), mix(a.r, b.r)};
}

struct Overhead {
  double x_min = 0.0;
  double y_max = 0.0;
  double cell = 0.1;
  cv::Point px(double x, double y) const {
    return {static_cast<int>(std::lround((x - x_min) / cell)),
            static_cast<int>(std::lround((y_max - y) / cell))};
  }
  int len(double metres) const { return std::max(1, static_cast<int>(std::lround(metres / cell))); }
};

// The true cost in colour, north up, with the objects outlined, the straight line from start to
// goal, the start (blue), the goal circle (magenta) and the snapshot pose (white, with the
// direction each eye looks).
bool write_overhead(const std::string& png_path, const std::string& pgm_path,
                    const sim::Course& course, const sim::World& world, const sim::CameraRig& rig,
                    const sim::VehiclePose& pose, double pose_time_s, std::ostream& out,
                    std::string& error) {
  const sim::GridGeometry& g = world.geometry();
  const double extent = std::max(g.x_max() - g.x_min, g.y_max() - g.y_min);
  const double cell = std::max(g.cell, extent / kOverheadMaxPixels);
  const sim::CostRaster raster = sim::true_cost_raster(world, cell);
  if (!sim::write_pgm(pgm_path, raster, error))
    return false;
  out << "wrote " << pgm_path << " " << raster.cols << "x" << raster.rows << " (true cost, " << cell
      << " m a pixel, north up)\n";

  cv::Mat img(static_cast<int>(raster.rows), static_cast<int>(raster.cols), CV_8UC3);
  for (std::size_t r = 0; r < raster.rows; ++r)
    for (std::size_t c = 0; c < raster.cols; ++c)
      img.at<cv::Vec3b>(static_cast<int>(r), static_cast<int>(c)) =
          cost_colour(raster.cells[r * raster.cols + c]);
  const Overhead o{g.x_min, g.y_min + cell * static_cast<double>(raster.rows - 1), cell};
  const cv::Scalar canopy(0, 90, 0), bush(150, 180, 0), rock(150, 150, 150), fence(0, 140, 255);
  for (const sim::Tree& t : world.trees())
    cv::circle(img, o.px(t.x, t.y), o.len(t.canopy_radius), canopy, 1, cv::LINE_AA);
  for (const sim::Bush& b : world.bushes())
    cv::circle(img, o.px(b.x, b.y), o.len(b.radius), bush, 1, cv::LINE_AA);
  for (const sim::Rock& k : world.rocks())
    cv::circle(img, o.px(k.x, k.y), o.len(k.radius), rock, 1, cv::LINE_AA);
  for (const sim::FenceSegment& f : world.fences())
    cv::line(img, o.px(f.x0, f.y0), o.px(f.x1, f.y1), fence, 2, cv::LINE_AA);

  const cv::Point start = o.px(course.start_x, course.start_y);
  const cv::Point goal = o.px(course.goal_x, course.goal_y);
  cv::line(img, start, goal, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  const cv::Scalar magenta(255, 0, 255), blue(255, 80, 0), white(255, 255, 255);
  cv::circle(img, goal, std::max(4, o.len(course.goal_radius_m)), magenta, 2, cv::LINE_AA);
  cv::drawMarker(img, goal, magenta, cv::MARKER_CROSS, 10, 2);
  cv::circle(img, start, 5, blue, cv::FILLED, cv::LINE_AA);
  const double arrow_m = 3.0 * cell / 0.1;  // a visible length at any scale
  const auto ahead = [&](double x, double y, double yaw, double metres) {
    return o.px(x + metres * std::cos(yaw), y + metres * std::sin(yaw));
  };
  cv::arrowedLine(img, start, ahead(course.start_x, course.start_y, course.start_yaw_rad, arrow_m),
                  blue, 2, cv::LINE_AA, 0, 0.3);
  const cv::Point here = o.px(pose.x, pose.y);
  for (std::size_t eye = 0; eye < sim::kEyeCount; ++eye) {
    const sim::EyeMount& m = rig.config().eyes[eye];
    cv::line(img, here, ahead(pose.x, pose.y, pose.yaw + m.yaw_rad, 1.5 * arrow_m),
             cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  }
  cv::arrowedLine(img, here, ahead(pose.x, pose.y, pose.yaw, arrow_m), white, 2, cv::LINE_AA, 0,
                  0.3);
  cv::circle(img, here, 3, white, cv::FILLED, cv::LINE_AA);
  std::ostringstream title;
  title << course.name << ", t = " << pose_time_s << " s, " << cell << " m/pixel";
  cv::putText(img, title.str(), {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  bool ok = false;
  try {
    ok = cv::imwrite(png_path, img, kPngParams);
  } catch (const cv::Exception& e) {
    error = png_path + ": " + e.what();
    return false;
  }
  if (!ok) {
    error = png_path + ": cannot write the PNG";
    return false;
  }
  out << "wrote " << png_path << " " << img.cols << "x" << img.rows
      << " (true cost pale 0, green 31, yellow 122, red 250, lethal near-black; canopies, bushes, "
         "rocks outlined, fences orange; start blue, goal magenta, pose white with the eyes' "
         "view lines)\n";
  return true;
}

bool write_legend(const std::string& path, std::ostream& out, std::string& error) {
  std::ostringstream text;
  text << "# label value, name, R G B in the *_labels.png palette\n";
  for (const LabelColour& c : kLabelColours)
    text << static_cast<int>(c.label) << ' ' << sim::to_string(c.label) << ' '
         << static_cast<int>(c.rgb.r) << ' ' << static_cast<int>(c.rgb.g) << ' '
         << static_cast<int>(c.rgb.b) << '\n';
  std::ofstream f(path, std::ios::trunc);
  if (!(f << text.str()) || !f.flush()) {
    error = path + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  out << "wrote " << path << " (label legend):\n" << text.str();
  return true;
}

}  // namespace

std::string resolve_course_path(const std::string& name) {
  if (name.find('/') != std::string::npos ||
      (name.size() > 5 && name.compare(name.size() - 5, 5, ".toml") == 0))
    return name;
  const std::string local = "config/courses/" + name + ".toml";
#ifdef TRAVERSE_SOURCE_DIR
  std::error_code ec;
  if (!fs::exists(local, ec)) {
    const std::string source = std::string(TRAVERSE_SOURCE_DIR) + "/" + local;
    if (fs::exists(source, ec))
      return source;
  }
#endif
  return local;
}

int run_sim_snapshot_command(const SimSnapshotOptions& options, std::ostream& out,
                             std::ostream& err) {
  if (options.course.empty() || options.out.empty()) {
    err << "error: --course and --out are required\n";
    return 1;
  }
  if (!std::isfinite(options.time_s) || options.time_s < 0.0) {
    err << "error: --time " << options.time_s << ": must be a time in seconds, 0 or more\n";
    return 1;
  }
  if (options.width < 16 || options.height < 16 || options.width > kSnapshotMaxSide ||
      options.height > kSnapshotMaxSide) {
    err << "error: --width/--height " << options.width << "x" << options.height
        << ": each must be 16.." << kSnapshotMaxSide << "\n";
    return 1;
  }
  std::vector<std::size_t> eyes;
  if (options.eye == "left" || options.eye == "both")
    eyes.push_back(0);
  if (options.eye == "right" || options.eye == "both")
    eyes.push_back(1);
  if (eyes.empty()) {
    err << "error: --eye " << options.eye << ": must be left, right or both\n";
    return 1;
  }

  const std::string course_path = resolve_course_path(options.course);
  auto course = std::make_unique<sim::Course>();
  rcs::ConfigError config_error;
  if (!sim::load_course(course_path, *course, config_error)) {
    err << "error: " << config_error.to_string() << "\n";
    return 1;
  }
  sim::CameraRigConfig rig_config = sim::default_camera_rig();
  if (!options.cameras.empty() &&
      !sim::load_camera_rig(options.cameras, rig_config, config_error)) {
    err << "error: " << config_error.to_string() << "\n";
    return 1;
  }
  rig_config.width = options.width;
  rig_config.height = options.height;

  std::error_code ec;
  fs::create_directories(options.out, ec);
  if (ec || !fs::is_directory(options.out, ec)) {
    err << "error: " << options.out << ": cannot create the output directory ("
        << (ec ? ec.message() : std::string("not a directory")) << ")\n";
    return 1;
  }

  cv::setNumThreads(0);
  auto world = std::make_unique<sim::World>();
  sim::build_world(course->world, *world);
  const sim::CameraRig rig(rig_config);
  auto renderer = std::make_unique<sim::StereoRenderer>();
  std::string error;
  if (!renderer->open(*world, rig, error)) {
    err << "error: " << course_path << ": " << error << "\n";
    return 1;
  }
  const sim::VehiclePose pose = pose_at(*course, *world, options.time_s);
  out << "course " << course->name << " (" << course_path << "), t = " << options.time_s
      << " s: vehicle at x " << pose.x << " y " << pose.y << " z " << pose.z << " m, yaw "
      << pose.yaw * 180.0 / std::numbers::pi << " deg (straight line start -> goal at "
      << kSnapshotSpeedMps << " m/s)\n";

  const std::array<Rgb, 256> palette = label_palette();
  const auto file = [&](const std::string& name) {
    return (fs::path(options.out) / name).string();
  };
  for (const std::size_t eye : eyes) {
    if (!renderer->render(pose, options.time_s, eye)) {
      err << "error: rendering eye " << eye << " failed\n";
      return 1;
    }
    const std::string prefix = rig_config.eyes[eye].name + "_eye_";
    for (std::size_t side = 0; side < 2; ++side) {
      const std::string base = prefix + kSideNames[side];
      const std::string image_path = file(base + ".png");
      if (!write_bgr_png(image_path, renderer->image(side), error)) {
        err << "error: " << error << "\n";
        return 1;
      }
      const sim::CameraTruth& truth = renderer->truth(side);
      PfmImage depth;
      depth.width = options.width;
      depth.height = options.height;
      depth.pixels.resize(truth.depth.size());
      std::vector<std::uint8_t> labels(truth.label.size());
      std::size_t sky = 0;
      for (std::size_t i = 0; i < truth.depth.size(); ++i) {
        const bool is_sky = truth.label[i] == PixelLabel::kSky || truth.depth[i] <= 0.0f;
        depth.pixels[i] = is_sky ? std::numeric_limits<float>::infinity() : truth.depth[i];
        labels[i] = static_cast<std::uint8_t>(truth.label[i]);
        sky += is_sky ? 1 : 0;
      }
      const std::string depth_path = file(base + "_depth.pfm");
      const std::string labels_path = file(base + "_labels.png");
      if (!write_pfm(depth_path, depth, error) ||
          !write_indexed_png(labels_path, options.width, options.height, labels.data(), palette,
                             error)) {
        err << "error: " << error << "\n";
        return 1;
      }
      out << "wrote " << image_path << " " << options.width << "x" << options.height << ", "
          << depth_path << " (depth along the optical axis, m; sky " << sky << " pixels = inf), "
          << labels_path << "\n";
    }
    const std::string calib_path = file(prefix + "calib.yaml");
    if (!sim::write_stereo_calibration(rig, eye, calib_path, error)) {
      err << "error: " << error << "\n";
      return 1;
    }
    out << "wrote " << calib_path << " (OpenCV stereo calibration, f " << rig.focal_px()
        << " px, baseline " << rig_config.eyes[eye].baseline_m << " m)\n";
  }
  if (!write_legend(file("labels.txt"), out, error) ||
      !write_overhead(file("overhead.png"), file("overhead_cost.pgm"), *course, *world, rig, pose,
                      options.time_s, out, error)) {
    err << "error: " << error << "\n";
    return 1;
  }
  return 0;
}

}  // namespace traverse::tools
