// SP1 stereo: our block matcher (vector and scalar kernels) against OpenCV's StereoBM and
// StereoSGBM with the same parameters and disparity range on the same 512x384 pair, Middlebury
// Aloe scaled from the test fixtures (DESIGN.md sections 3 and 10; docs/stereo.md; issue 5's
// targets: time at most 1.0x StereoBM's, bad-2 at most StereoBM's + 1 point). Prints time ratios
// from the fastest of interleaved calls (thread CPU time: all run on this thread, one OpenCV
// thread), bad-1 and bad-2 against ground truth on Aloe and on simulator frames, and the heap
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
  if (ours < 0) {
    std::printf("allocations per call: not counted in this build (configure with tests on)\n");
    return;
  }
  std::printf("allocations per call: ours %.1f, StereoBM %.1f\n", ours, peer);
}

}  // namespace
}  // namespace traverse::perception

int main(int argc, char** argv) {
  using namespace traverse::perception;
  cv::setNumThreads(0);  // StereoBM would otherwise split rows over a thread pool
  benchmark::RegisterBenchmark("stereo_ours_vector", bm_ours, MatcherKernel::kVector);
  benchmark::RegisterBenchmark("stereo_ours_scalar", bm_ours, MatcherKernel::kScalar);
  benchmark::RegisterBenchmark("opencv_stereo_bm", bm_stereo_bm);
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
  print_allocations();
  return 0;
}
