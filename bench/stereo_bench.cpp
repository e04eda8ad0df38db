// SP1 stereo: our matchers (block matcher and semi-global matcher, vector and scalar kernels)
// against OpenCV's StereoBM and StereoSGBM with the same disparity range on the same pairs
// (DESIGN.md sections 3 and 10; docs/stereo.md). Issue 5's targets for the block matcher (time at
// most 1.0x StereoBM's, bad-2 at most StereoBM's + 1 point) and issue 31's for the semi-global one
// (time at most 1.5x StereoBM's at 512x384; bad-2 with invalid pixels counted as bad within 1 point
// of StereoSGBM's best of block sizes 3, 5, 7 with P1 = 8 b^2, P2 = 32 b^2 in MODE_SGBM and
// MODE_HH). Prints time ratios at 256x192, 512x384 and 1024x768 from the fastest of interleaved
// calls (thread CPU time: all run on this thread, one OpenCV thread), bad-1, bad-2 and density
// against ground truth on Aloe and on simulator frames at 256x192 and 512x384, and the heap
// allocations per call.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/stereo/disparity_matcher.hpp"
#include "perception/stereo/sgm_matcher.hpp"
#include "sim/camera/stereo_renderer.hpp"
#include "sim/course/course.hpp"
#include "sim/world/world_builder.hpp"
#if defined(TRAVERSE_COUNT_ALLOCATIONS)
#include "tests/support/alloc_guard.hpp"
#endif

namespace traverse::perception {
namespace {

constexpr int kWidth = 512;
constexpr int kHeight = 384;
constexpr int kDisparities = 96;  // Aloe's largest disparity at this width is about 84 px
constexpr int kWindow = 9;

struct Inputs {
  cv::Mat left, right;
  cv::Mat truth;  // CV_32F, disparity in pixels at this size; 0 where unknown
  bool ok = false;
};

const Inputs& inputs() {
  static const Inputs in = [] {
    Inputs i;
    const std::string dir = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/stereo/";
    const cv::Mat l = cv::imread(dir + "aloeL.jpg", cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread(dir + "aloeR.jpg", cv::IMREAD_GRAYSCALE);
    if (l.empty() || r.empty())
      return i;
    cv::resize(l, i.left, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
    cv::resize(r, i.right, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
    // Middlebury 2006 full-size truth: disparity in full-size pixels as the grey value, 0 unknown.
    const cv::Mat t = cv::imread(dir + "aloeGT.png", cv::IMREAD_GRAYSCALE);
    if (!t.empty()) {
      cv::Mat scaled;
      cv::resize(t, scaled, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_NEAREST);
      scaled.convertTo(i.truth, CV_32F, static_cast<double>(kWidth) / t.cols);
    }
    i.ok = true;
    return i;
  }();
  return in;
}

GreyView view_of(const cv::Mat& m) {
  return {m.data, m.cols, m.rows, static_cast<int>(m.step[0])};
}

MatcherParams our_params(MatcherKernel kernel) {
  MatcherParams p;
  p.num_disparities = kDisparities;
  p.window_size = kWindow;
  p.kernel = kernel;
  return p;
}

// The same filters as ours: x-Sobel prefilter capped at 31, texture 10, uniqueness 15 %,
// left-right difference 1 px, no speckle filter.
cv::Ptr<cv::StereoBM> make_stereo_bm() {
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(kDisparities, kWindow);
  bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);
  bm->setPreFilterCap(31);
  bm->setTextureThreshold(10);
  bm->setUniquenessRatio(15);
  bm->setDisp12MaxDiff(1);
  bm->setSpeckleWindowSize(0);
  return bm;
}

// SGBM as `traverse stereo --matcher opencv-sgbm` sets it: P1 = 8 and P2 = 32 per window pixel.
cv::Ptr<cv::StereoSGBM> make_stereo_sgbm() {
  constexpr int kArea = kWindow * kWindow;
  return cv::StereoSGBM::create(0, kDisparities, kWindow, 8 * kArea, 32 * kArea, 1, 31, 15, 0, 0,
                                cv::StereoSGBM::MODE_SGBM);
}

void bm_ours(benchmark::State& state, MatcherKernel kernel) {
  const Inputs& in = inputs();
  if (!in.ok) {
    state.SkipWithError("fixture images missing");
    return;
  }
  DisparityMatcher matcher(kWidth, kHeight, our_params(kernel));
  std::vector<std::int16_t> out(static_cast<std::size_t>(kWidth) * kHeight);
  MatchStats stats;
  for (auto _ : state) {
    matcher.match(view_of(in.left), view_of(in.right), {out.data(), kWidth, kHeight, kWidth},
                  &stats);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["valid"] = stats.valid;
}

void bm_sgm(benchmark::State& state) {
  const Inputs& in = inputs();
  if (!in.ok) {
    state.SkipWithError("fixture images missing");
    return;
  }
  MatcherParams p = our_params(MatcherKernel::kVector);
  p.method = MatcherMethod::kSemiGlobal;
  p.subpixel = SubpixelFit::kParabola;
  SgmMatcher matcher(kWidth, kHeight, p);
  std::vector<std::int16_t> out(static_cast<std::size_t>(kWidth) * kHeight);
  MatchStats stats;
  for (auto _ : state) {
    matcher.match(view_of(in.left), view_of(in.right), {out.data(), kWidth, kHeight, kWidth},
                  &stats);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["valid"] = stats.valid;
}

void bm_stereo_bm(benchmark::State& state) {
  const Inputs& in = inputs();
  if (!in.ok) {
    state.SkipWithError("fixture images missing");
    return;
  }
  cv::Ptr<cv::StereoBM> bm = make_stereo_bm();
  cv::Mat out(kHeight, kWidth, CV_16SC1);
  for (auto _ : state) {
    bm->compute(in.left, in.right, out);
    benchmark::DoNotOptimize(out.data);
    benchmark::ClobberMemory();
  }
}

// Heap allocations per call, after one warm-up call; -1 when this build cannot count.
template <class Fn>
double allocations_per_call(Fn&& call) {
#if defined(TRAVERSE_COUNT_ALLOCATIONS)
  constexpr int kCalls = 5;
  return static_cast<double>(test::allocations_in_steady_state(1, kCalls, call)) / kCalls;
#else
  (void)call;
  return -1.0;
#endif
}

// Thread CPU time of one call, in nanoseconds.
template <class Fn>
double cpu_ns(Fn&& call) {
  timespec a{}, b{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
  call();
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
  return static_cast<double>(b.tv_sec - a.tv_sec) * 1e9 +
         static_cast<double>(b.tv_nsec - a.tv_nsec);
}

// The three matchers called in turn, round after round, keeping each one's fastest call: on a
// shared, loaded machine this keeps the ratios stable where back-to-back runs are not.
void print_interleaved_ratios(int rounds) {
  const Inputs& in = inputs();
  if (!in.ok)
    return;
  DisparityMatcher vector(kWidth, kHeight, our_params(MatcherKernel::kVector));
  DisparityMatcher scalar(kWidth, kHeight, our_params(MatcherKernel::kScalar));
  cv::Ptr<cv::StereoBM> bm = make_stereo_bm();
  cv::Ptr<cv::StereoSGBM> sgbm = make_stereo_sgbm();
  std::vector<std::int16_t> out(static_cast<std::size_t>(kWidth) * kHeight);
  cv::Mat bm_out(kHeight, kWidth, CV_16SC1);
  const DisparityView view{out.data(), kWidth, kHeight, kWidth};
  double best[4] = {1e30, 1e30, 1e30, 1e30};
  for (int i = 0; i < rounds; ++i) {
    best[0] =
        std::min(best[0], cpu_ns([&] { vector.match(view_of(in.left), view_of(in.right), view); }));
    best[1] =
        std::min(best[1], cpu_ns([&] { scalar.match(view_of(in.left), view_of(in.right), view); }));
    best[2] = std::min(best[2], cpu_ns([&] { bm->compute(in.left, in.right, bm_out); }));
    if (i % 4 == 0)  // SGBM is slow: a quarter of the rounds is enough for its fastest call
      best[3] = std::min(best[3], cpu_ns([&] { sgbm->compute(in.left, in.right, bm_out); }));
  }
  std::printf(
      "fastest of %d interleaved calls: ours vector %.2f ms, ours scalar %.2f ms, "
      "StereoBM %.2f ms, StereoSGBM %.2f ms\n",
      rounds, best[0] / 1e6, best[1] / 1e6, best[2] / 1e6, best[3] / 1e6);
  std::printf("ratio stereo_vector_vs_stereo_bm = %.2f (ours/peer, lower is better)\n",
              best[0] / best[2]);
  std::printf("ratio stereo_scalar_vs_stereo_bm = %.2f (ours/peer, lower is better)\n",
              best[1] / best[2]);
  std::printf("ratio stereo_vector_vs_scalar = %.2f (vector/scalar, lower is better)\n",
              best[0] / best[1]);
  std::printf("ratio stereo_vector_vs_stereo_sgbm = %.2f (ours/peer, lower is better)\n",
              best[0] / best[3]);
  std::printf("target time <= 1.0x StereoBM: %s\n", best[0] <= best[2] ? "met" : "NOT met");
}

// Accuracy against ground truth over the pixels every matcher can match (full window, full
// disparity range): the share with truth that each one marks valid, and bad-1 / bad-2, the
// percentage of those valid pixels whose error exceeds 1 / 2 px (Middlebury's measure on a
// sparse result).
struct Accuracy {
  double density = 0, bad1 = 0, bad2 = 0;
};
Accuracy accuracy(const cv::Mat& disparity, std::int16_t invalid_below, const cv::Mat& truth) {
  const int r = kWindow / 2;
  long known = 0, valid = 0, bad1 = 0, bad2 = 0;
  for (int y = r; y < kHeight - r; ++y) {
    for (int x = kDisparities - 1 + r; x < kWidth - r; ++x) {
      const float t = truth.at<float>(y, x);
      if (!(t > 0.0F))
        continue;
      ++known;
      const std::int16_t d = disparity.at<std::int16_t>(y, x);
      if (d < invalid_below)
        continue;
      ++valid;
      const double e = std::fabs(d / static_cast<double>(kDisparityScale) - t);
      bad1 += e > 1.0;
      bad2 += e > 2.0;
    }
  }
  Accuracy a;
  if (known > 0)
    a.density = 100.0 * static_cast<double>(valid) / static_cast<double>(known);
  if (valid > 0) {
    a.bad1 = 100.0 * static_cast<double>(bad1) / static_cast<double>(valid);
    a.bad2 = 100.0 * static_cast<double>(bad2) / static_cast<double>(valid);
  }
  return a;
}

// Our matcher, StereoBM and StereoSGBM on one rectified grey pair; returns ours and StereoBM's.
void print_accuracy(const char* scene, const cv::Mat& left, const cv::Mat& right,
                    const cv::Mat& truth, Accuracy& ours_out, Accuracy& bm_out) {
  DisparityMatcher matcher(kWidth, kHeight, our_params(MatcherKernel::kVector));
  cv::Mat ours(kHeight, kWidth, CV_16SC1), bm(kHeight, kWidth, CV_16SC1),
      sgbm(kHeight, kWidth, CV_16SC1);
  matcher.match(view_of(left), view_of(right),
                {ours.ptr<std::int16_t>(), kWidth, kHeight, static_cast<int>(ours.step[0] / 2)});
  make_stereo_bm()->compute(left, right, bm);
  make_stereo_sgbm()->compute(left, right, sgbm);
  // OpenCV marks invalid pixels with (min_disparity - 1) * 16 = -16; ours with -32768.
  const Accuracy a = accuracy(ours, 0, truth);
  const Accuracy b = accuracy(bm, 0, truth);
  const Accuracy c = accuracy(sgbm, 0, truth);
  std::printf(
      "%-26s ours %5.1f%% valid, bad-1 %5.2f%%, bad-2 %5.2f%% | StereoBM %5.1f%%, %5.2f%%, "
      "%5.2f%% | StereoSGBM %5.1f%%, %5.2f%%, %5.2f%%\n",
      scene, a.density, a.bad1, a.bad2, b.density, b.bad1, b.bad2, c.density, c.bad1, c.bad2);
  ours_out = a;
  bm_out = b;
}

// Simulator frames with exact truth (depth per pixel; the rig is an undistorted, rectified
// pinhole pair): eye 0 at the open_field start pose and a few poses along the course.
void print_sim_accuracy() {
  using namespace traverse::sim;
  Course course;
  traverse::rcs::ConfigError error;
  if (!load_course(TRAVERSE_SOURCE_DIR "/config/courses/open_field.toml", course, error)) {
    std::printf("simulator frames: %s\n", error.to_string().c_str());
    return;
  }
  auto world = std::make_unique<World>();
  build_world(course.world, *world);
  CameraRigConfig config = default_camera_rig();
  config.width = kWidth;
  config.height = kHeight;
  config.k1 = config.k2 = 0.0;
  const CameraRig rig(config);
  StereoRenderer renderer;
  std::string why;
  if (!renderer.open(*world, rig, why)) {
    std::printf("simulator frames: %s\n", why.c_str());
    return;
  }
  const double f_b = rig.focal_px() * config.eyes[0].baseline_m;
  double worst_margin = 1e9;
  const double ahead[] = {0.0, 15.0, 30.0};
  for (double s : ahead) {
    const double x = course.start_x + s * std::cos(course.start_yaw_rad);
    const double y = course.start_y + s * std::sin(course.start_yaw_rad);
    const VehiclePose pose{x, y, world->height(x, y), course.start_yaw_rad, 0.0, 0.0};
    renderer.render(pose, 0.0, 0);
    cv::Mat grey[2];
    for (std::size_t side = 0; side < 2; ++side) {
      const auto& im = renderer.image(side);
      const cv::Mat bgr(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data),
                        static_cast<std::size_t>(im.stride));
      cv::cvtColor(bgr, grey[side], cv::COLOR_BGR2GRAY);
    }
    cv::Mat truth(kHeight, kWidth, CV_32F);
    for (int v = 0; v < kHeight; ++v) {
      for (int u = 0; u < kWidth; ++u) {
        const float z = renderer.truth(0).depth_at(u, v, kWidth);
        truth.at<float>(v, u) = z > 0.0F ? static_cast<float>(f_b / z) : 0.0F;
      }
    }
    char name[64];
    std::snprintf(name, sizeof(name), "sim open_field +%.0f m", s);
    Accuracy a, b;
    print_accuracy(name, grey[0], grey[1], truth, a, b);
    worst_margin = std::min(worst_margin, b.bad2 + 1.0 - a.bad2);
  }
  std::printf("target bad-2 <= StereoBM's + 1 on simulator frames: %s\n",
              worst_margin >= 0.0 ? "met" : "NOT met");
}

// ---- The semi-global matcher (issue 31) at several sizes ----

int disparities_for(int width) {
  return std::max(16, (96 * width / 512 + 15) / 16 * 16);  // Aloe needs about 84 at 512 wide
}

MatcherParams sgm_params(int num_disparities, MatcherKernel kernel = MatcherKernel::kVector) {
  MatcherParams p;
  p.method = MatcherMethod::kSemiGlobal;
  p.num_disparities = num_disparities;
  p.subpixel = SubpixelFit::kParabola;
  p.kernel = kernel;
  return p;
}

MatcherParams block_params(int num_disparities) {
  MatcherParams p;
  p.num_disparities = num_disparities;
  p.window_size = kWindow;
  return p;
}

cv::Ptr<cv::StereoBM> stereo_bm_for(int num_disparities) {
  cv::Ptr<cv::StereoBM> bm = make_stereo_bm();
  bm->setNumDisparities(num_disparities);
  return bm;
}

// StereoSGBM as issue 31 asks for it: block b, P1 = 8 b^2, P2 = 32 b^2, the other settings as
// `traverse stereo --matcher opencv-sgbm` (cap 31, uniqueness 15, left-right 1 px, no speckle
// filter).
struct SgbmSetting {
  int block;
  int mode;
  const char* name;
};
constexpr SgbmSetting kSgbmSettings[] = {
    {3, cv::StereoSGBM::MODE_SGBM, "SGBM b3"}, {5, cv::StereoSGBM::MODE_SGBM, "SGBM b5"},
    {7, cv::StereoSGBM::MODE_SGBM, "SGBM b7"}, {3, cv::StereoSGBM::MODE_HH, "HH b3"},
    {5, cv::StereoSGBM::MODE_HH, "HH b5"},     {7, cv::StereoSGBM::MODE_HH, "HH b7"},
};
cv::Ptr<cv::StereoSGBM> stereo_sgbm_for(int num_disparities, const SgbmSetting& s) {
  const int area = s.block * s.block;
  return cv::StereoSGBM::create(0, num_disparities, s.block, 8 * area, 32 * area, 1, 31, 15, 0, 0,
                                s.mode);
}

struct Scene {
  std::string name;
  cv::Mat left, right, truth;  // grey, grey, CV_32F disparity in pixels (0: unknown)
};

Scene aloe_scene(int w, int h) {
  Scene s;
  const std::string dir = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/stereo/";
  const cv::Mat l = cv::imread(dir + "aloeL.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat r = cv::imread(dir + "aloeR.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat t = cv::imread(dir + "aloeGT.png", cv::IMREAD_GRAYSCALE);
  if (l.empty() || r.empty() || t.empty())
    return s;
  char name[64];
  std::snprintf(name, sizeof(name), "aloe %dx%d", w, h);
  s.name = name;
  cv::resize(l, s.left, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::resize(r, s.right, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::Mat scaled;
  cv::resize(t, scaled, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
  scaled.convertTo(s.truth, CV_32F, static_cast<double>(w) / t.cols);
  return s;
}

// Eye 0 on open_field at the start pose and 15 and 30 m along the start heading: exact depth per
// pixel, undistorted rectified rig.
std::vector<Scene> sim_scenes(int w, int h) {
  using namespace traverse::sim;
  std::vector<Scene> scenes;
  Course course;
  traverse::rcs::ConfigError error;
  if (!load_course(TRAVERSE_SOURCE_DIR "/config/courses/open_field.toml", course, error))
    return scenes;
  auto world = std::make_unique<World>();
  build_world(course.world, *world);
  CameraRigConfig config = default_camera_rig();
  config.width = w;
  config.height = h;
  config.k1 = config.k2 = 0.0;
  const CameraRig rig(config);
  StereoRenderer renderer;
  std::string why;
  if (!renderer.open(*world, rig, why))
    return scenes;
  const double f_b = rig.focal_px() * config.eyes[0].baseline_m;
  for (double ahead : {0.0, 15.0, 30.0}) {
    const double x = course.start_x + ahead * std::cos(course.start_yaw_rad);
    const double y = course.start_y + ahead * std::sin(course.start_yaw_rad);
    renderer.render({x, y, world->height(x, y), course.start_yaw_rad, 0.0, 0.0}, 0.0, 0);
    Scene s;
    char name[64];
    std::snprintf(name, sizeof(name), "sim +%.0f m %dx%d", ahead, w, h);
    s.name = name;
    cv::Mat grey[2];
    for (std::size_t side = 0; side < 2; ++side) {
      const auto& im = renderer.image(side);
      const cv::Mat bgr(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data),
                        static_cast<std::size_t>(im.stride));
      cv::cvtColor(bgr, grey[side], cv::COLOR_BGR2GRAY);
    }
    s.left = grey[0];
    s.right = grey[1];
    s.truth = cv::Mat(h, w, CV_32F);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const float z = renderer.truth(0).depth_at(u, v, w);
        s.truth.at<float>(v, u) = z > 0.0F ? static_cast<float>(f_b / z) : 0.0F;
      }
    }
    scenes.push_back(std::move(s));
  }
  return scenes;
}

// Over every pixel with truth: bad-1 / bad-2 of the valid ones, bad-2 with invalid pixels counted
// as bad, density. Disparities below 0 (OpenCV's -16, our -32768) are invalid.
// bad2_right: the same as bad2_all over the columns x >= x_full only, where every matcher searches
// the whole range (OpenCV's matchers give no disparity left of them, ours search part of it).
struct FullScore {
  double bad1 = 0, bad2 = 0, bad2_all = 0, density = 0, bad2_right = 0;
};
FullScore full_score(const cv::Mat& disparity, const cv::Mat& truth, int x_full) {
  long known = 0, valid = 0, bad1 = 0, bad2 = 0, known_right = 0, bad_right = 0;
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      const float t = truth.at<float>(y, x);
      if (!(t > 0.0F))
        continue;
      ++known;
      known_right += x >= x_full;
      const std::int16_t d = disparity.at<std::int16_t>(y, x);
      if (d < 0) {
        bad_right += x >= x_full;
        continue;
      }
      ++valid;
      const double e = std::fabs(d / static_cast<double>(kDisparityScale) - t);
      bad1 += e > 1.0;
      bad2 += e > 2.0;
      bad_right += x >= x_full && e > 2.0;
    }
  }
  FullScore f;
  auto pct = [](long a, long b) {
    return b > 0 ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 0.0;
  };
  f.bad1 = pct(bad1, valid);
  f.bad2 = pct(bad2, valid);
  f.bad2_all = pct(bad2 + (known - valid), known);
  f.density = pct(valid, known);
  f.bad2_right = pct(bad_right, known_right);
  return f;
}

cv::Mat run_ours(const Scene& s, const MatcherParams& p) {
  cv::Mat out(s.left.rows, s.left.cols, CV_16SC1);
  const DisparityView view{out.ptr<std::int16_t>(), out.cols, out.rows,
                           static_cast<int>(out.step[0] / 2)};
  if (p.method == MatcherMethod::kSemiGlobal) {
    SgmMatcher m(out.cols, out.rows, p);
    m.match(view_of(s.left), view_of(s.right), view);
  } else {
    DisparityMatcher m(out.cols, out.rows, p);
    m.match(view_of(s.left), view_of(s.right), view);
  }
  return out;
}

void print_row(const char* who, const FullScore& f) {
  std::printf(
      "    %-12s bad-1 %5.2f %%  bad-2 %5.2f %%  bad-2 (invalid bad) %5.2f %%, right of the "
      "range %5.2f %%  density %5.1f %%\n",
      who, f.bad1, f.bad2, f.bad2_all, f.bad2_right, f.density);
}

// Every scene at 256x192 and 512x384: ours (semi-global and block), StereoBM, and each StereoSGBM
// setting; the target compares ours with the best of them on bad-2 with invalid pixels as bad.
void print_sgm_accuracy() {
  double worst_margin = 1e9;
  for (const cv::Size size : {cv::Size(256, 192), cv::Size(512, 384)}) {
    std::vector<Scene> scenes;
    scenes.push_back(aloe_scene(size.width, size.height));
    for (Scene& s : sim_scenes(size.width, size.height))
      scenes.push_back(std::move(s));
    const int nd = disparities_for(size.width);
    for (const Scene& s : scenes) {
      if (s.left.empty())
        continue;
      const int x_full = nd - 1 + kWindow / 2;
      std::printf("%s, %d disparities, every pixel with truth:\n", s.name.c_str(), nd);
      const FullScore sgm = full_score(run_ours(s, sgm_params(nd)), s.truth, x_full);
      print_row("ours sgm", sgm);
      print_row("ours block", full_score(run_ours(s, block_params(nd)), s.truth, x_full));
      cv::Mat bm_out;
      stereo_bm_for(nd)->compute(s.left, s.right, bm_out);
      print_row("StereoBM", full_score(bm_out, s.truth, x_full));
      FullScore best;
      best.bad2_all = 1e9;
      const char* best_name = "";
      double best_right = 1e9;
      for (const SgbmSetting& setting : kSgbmSettings) {
        cv::Mat out;
        stereo_sgbm_for(nd, setting)->compute(s.left, s.right, out);
        const FullScore f = full_score(out, s.truth, x_full);
        print_row(setting.name, f);
        if (f.bad2_all < best.bad2_all) {
          best = f;
          best_name = setting.name;
        }
        best_right = std::min(best_right, f.bad2_right);
      }
      std::printf("    right of the range: ours %.2f %%, StereoSGBM's best %.2f %%\n",
                  sgm.bad2_right, best_right);
      std::printf(
          "    bad-2 (invalid bad): ours %.2f %%, StereoSGBM's best (%s) %.2f %%, margin %+.2f\n",
          sgm.bad2_all, best_name, best.bad2_all, best.bad2_all + 1.0 - sgm.bad2_all);
      worst_margin = std::min(worst_margin, best.bad2_all + 1.0 - sgm.bad2_all);
    }
  }
  std::printf("target sgm bad-2 (invalid bad) <= StereoSGBM's best + 1 on every scene: %s\n",
              worst_margin >= 0.0 ? "met" : "NOT met");
}

// Interleaved calls at each size: the semi-global matcher's time against StereoBM's (issue 31:
// at most 1.5x at 512x384), StereoSGBM's (MODE_SGBM, block 5) and our block matcher's.
void print_sgm_timing() {
  for (const cv::Size size : {cv::Size(256, 192), cv::Size(512, 384), cv::Size(1024, 768)}) {
    const Scene s = aloe_scene(size.width, size.height);
    if (s.left.empty())
      return;
    const int nd = disparities_for(size.width);
    const int w = size.width, h = size.height;
    SgmMatcher sgm(w, h, sgm_params(nd));
    SgmMatcher sgm_sse2(w, h, sgm_params(nd));  // the 16-lane kernel, as NEON runs it
    MatcherParams five = sgm_params(nd);
    five.sgm_paths = 5;  // and the two diagonal paths (MODE_SGBM's five)
    SgmMatcher sgm5(w, h, five);
    const bool avx2 = sgm.set_avx2(true);
    std::printf("%dx%d: the semi-global matcher takes %.2f MB at start-up\n", w, h,
                static_cast<double>(sgm.bytes()) / 1e6);
    sgm_sse2.set_avx2(false);
    DisparityMatcher block(w, h, block_params(nd));
    cv::Ptr<cv::StereoBM> bm = stereo_bm_for(nd);
    cv::Ptr<cv::StereoSGBM> sgbm = stereo_sgbm_for(nd, kSgbmSettings[1]);
    std::vector<std::int16_t> out(static_cast<std::size_t>(w) * h);
    const DisparityView view{out.data(), w, h, w};
    cv::Mat cv_out(h, w, CV_16SC1);
    const int rounds = w <= 256 ? 24 : w <= 512 ? 12 : 5;
    double best[6] = {1e30, 1e30, 1e30, 1e30, 1e30, 1e30};
    for (int i = 0; i < rounds; ++i) {
      best[0] =
          std::min(best[0], cpu_ns([&] { sgm.match(view_of(s.left), view_of(s.right), view); }));
      best[4] = std::min(best[4],
                         cpu_ns([&] { sgm_sse2.match(view_of(s.left), view_of(s.right), view); }));
      best[1] = std::min(best[1], cpu_ns([&] { bm->compute(s.left, s.right, cv_out); }));
      best[2] =
          std::min(best[2], cpu_ns([&] { block.match(view_of(s.left), view_of(s.right), view); }));
      if (i % 3 == 0)
        best[3] = std::min(best[3], cpu_ns([&] { sgbm->compute(s.left, s.right, cv_out); }));
      if (i % 2 == 0)
        best[5] =
            std::min(best[5], cpu_ns([&] { sgm5.match(view_of(s.left), view_of(s.right), view); }));
    }
    std::printf(
        "%dx%d, %d disparities, fastest of %d interleaved calls: ours sgm %.2f ms (%s), 16-lane "
        "%.2f ms, StereoBM %.2f ms, ours block %.2f ms, StereoSGBM (b5) %.2f ms\n",
        w, h, nd, rounds, best[0] / 1e6, avx2 ? "AVX2" : "16-lane", best[4] / 1e6, best[1] / 1e6,
        best[2] / 1e6, best[3] / 1e6);
    std::printf("ratio stereo_sgm16_vs_stereo_bm_%dx%d = %.2f (16-lane kernel/peer)\n", w, h,
                best[4] / best[1]);
    std::printf("ratio stereo_sgm5_vs_stereo_bm_%dx%d = %.2f (five paths, %.2f ms/peer)\n", w, h,
                best[5] / best[1], best[5] / 1e6);
    std::printf("ratio stereo_sgm_vs_stereo_bm_%dx%d = %.2f (ours/peer, lower is better)\n", w, h,
                best[0] / best[1]);
    std::printf("ratio stereo_sgm_vs_stereo_sgbm_%dx%d = %.2f (ours/peer, lower is better)\n", w, h,
                best[0] / best[3]);
    std::printf("ratio stereo_sgm_vs_block_%dx%d = %.2f (ours/ours, lower is better)\n", w, h,
                best[0] / best[2]);
    if (w == 512)
      std::printf("target sgm time <= 1.5x StereoBM at 512x384: %s\n",
                  best[0] <= 1.5 * best[1] ? "met" : "NOT met");
  }
}

void print_allocations() {
  const Inputs& in = inputs();
  if (!in.ok)
    return;
  DisparityMatcher matcher(kWidth, kHeight, our_params(MatcherKernel::kVector));
  std::vector<std::int16_t> out(static_cast<std::size_t>(kWidth) * kHeight);
  const double ours = allocations_per_call([&] {
    matcher.match(view_of(in.left), view_of(in.right), {out.data(), kWidth, kHeight, kWidth});
  });
  cv::Ptr<cv::StereoBM> bm = make_stereo_bm();
  cv::Mat bm_out(kHeight, kWidth, CV_16SC1);
  const double peer = allocations_per_call([&] { bm->compute(in.left, in.right, bm_out); });
  SgmMatcher sgm(kWidth, kHeight, sgm_params(kDisparities));
  const double ours_sgm = allocations_per_call([&] {
    sgm.match(view_of(in.left), view_of(in.right), {out.data(), kWidth, kHeight, kWidth});
  });
  cv::Ptr<cv::StereoSGBM> sgbm = stereo_sgbm_for(kDisparities, kSgbmSettings[1]);
  const double peer_sgbm = allocations_per_call([&] { sgbm->compute(in.left, in.right, bm_out); });
  if (ours < 0) {
    std::printf("allocations per call: not counted in this build (configure with tests on)\n");
    return;
  }
  std::printf(
      "allocations per call: ours block %.1f, StereoBM %.1f, ours sgm %.1f, StereoSGBM %.1f\n",
      ours, peer, ours_sgm, peer_sgbm);
}

}  // namespace
}  // namespace traverse::perception

int main(int argc, char** argv) {
  using namespace traverse::perception;
  cv::setNumThreads(0);  // StereoBM would otherwise split rows over a thread pool
  benchmark::RegisterBenchmark("stereo_ours_vector", bm_ours, MatcherKernel::kVector);
  benchmark::RegisterBenchmark("stereo_ours_scalar", bm_ours, MatcherKernel::kScalar);
  benchmark::RegisterBenchmark("opencv_stereo_bm", bm_stereo_bm);
  benchmark::RegisterBenchmark("stereo_ours_sgm", bm_sgm);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  std::fflush(stdout);
  std::printf("\n");
  // Google Benchmark's own figures above come from runs minutes apart; the ratios come from
  // interleaved calls.
  print_interleaved_ratios(20);
  const Inputs& in = inputs();
  if (in.ok && !in.truth.empty()) {
    Accuracy a, b;
    print_accuracy("aloe 512x384, 96 disp", in.left, in.right, in.truth, a, b);
    std::printf("target bad-2 <= StereoBM's + 1 on Aloe: %s\n",
                a.bad2 <= b.bad2 + 1.0 ? "met" : "NOT met");
  }
  print_sim_accuracy();
  std::printf("\n");
  print_sgm_timing();
  std::printf("\n");
  print_sgm_accuracy();
  print_allocations();
  return 0;
}
