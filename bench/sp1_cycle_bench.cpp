// The whole SP1 cycle of one eye at 512x384 (paper section 3.1.1; DESIGN.md sections 1, 3 and 10):
// grab from memory, remap through StereoRectifier's maps, match, reproject, label obstacles, find
// negative-obstacle borders, build and publish the cost cells, on one core; its time against the
// 200 ms (5 Hz) and 66 ms (15 Hz) frame budgets. Then, on Middlebury Aloe at a third of full size
// (ground truth = grey value / 3), bad-1 and bad-2 of our matcher against cv::StereoBM and
// cv::StereoSGBM with the same disparity range, one thread each, and their time ratios from the
// fastest of interleaved calls (thread CPU time). The cycle is timed without and with colour
// classification (BGR frames, turned grey for the matcher; docs/sp1-nodes.md), and with the
// semi-global matcher (issue 31: at most 28 ms per eye).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/sp1/colour_stage.hpp"
#include "perception/sp1/opencv_rectify_stage.hpp"
#include "perception/sp1/sp1_node.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::perception {
namespace {

namespace camera = drivers::camera;

constexpr int kWidth = 512;
constexpr int kHeight = 384;
constexpr int kDisparities = 96;
constexpr int kWindow = 9;
const std::string kFixtures = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/stereo/";

template <class Fn>
double cpu_ns(Fn&& call) {
  timespec a{}, b{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
  call();
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
  return static_cast<double>(b.tv_sec - a.tv_sec) * 1e9 +
         static_cast<double>(b.tv_nsec - a.tv_nsec);
}

// One fixed grey pair, delivered every grab (copied into the node's ring, as a driver would).
class MemorySource final : public camera::FrameSource {
 public:
  MemorySource(cv::Mat left, cv::Mat right) : left_(std::move(left)), right_(std::move(right)) {
    format_ = {left_.cols, left_.rows,
               left_.channels() == 3 ? camera::PixelFormat::kBgr8 : camera::PixelFormat::kGrey8};
  }
  bool open(camera::OpenError&) override { return true; }
  camera::GrabResult grab(camera::StereoFrame& out) override {
    camera::copy_into(left_.data, static_cast<int>(left_.step[0]), left_.cols, left_.rows,
                      format_.format, out.left);
    camera::copy_into(right_.data, static_cast<int>(right_.step[0]), right_.cols, right_.rows,
                      format_.format, out.right);
    out.sequence = ++sequence_;
    ++counters_.frames;
    return {camera::GrabStatus::kFrame, camera::GrabError::kNone};
  }
  void close() override {}
  const camera::ImageFormat& format() const override { return format_; }
  const camera::FrameCounters& counters() const override { return counters_; }

 private:
  cv::Mat left_, right_;
  camera::ImageFormat format_;
  camera::FrameCounters counters_;
  std::uint64_t sequence_ = 0;
};

// A calibration of two 512x384 cameras with mild barrel distortion and a 0.12 m baseline, written
// at start-up so the remap does real work (the fixtures' calibration is for 640x480).
std::string write_calibration() {
  const std::string path =
      (std::filesystem::temp_directory_path() / "traverse_sp1_cycle_bench_calib.yml").string();
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  const cv::Mat m = (cv::Mat_<double>(3, 3) << 400, 0, 255.5, 0, 400, 191.5, 0, 0, 1);
  const cv::Mat d1 = (cv::Mat_<double>(1, 5) << -0.08, 0.01, 0, 0, 0);
  const cv::Mat d2 = (cv::Mat_<double>(1, 5) << -0.07, 0.01, 0, 0, 0);
  fs << "M1" << m << "D1" << d1 << "M2" << m << "D2" << d2;
  fs << "R" << cv::Mat::eye(3, 3, CV_64F) << "T" << (cv::Mat_<double>(3, 1) << -0.12, 0, 0);
  fs << "image_width" << kWidth << "image_height" << kHeight;
  return path;
}

struct Cycle {
  std::unique_ptr<MemorySource> source;
  OpenCvRectifyStage rectify;
  std::unique_ptr<Sp1Node> node;
  test::LocalChannel<rcs::NodeCommand> commands;
  test::LocalChannel<msg::LocalPose> pose;
  test::LocalChannel<msg::CostCellBatch> stereo{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CostCellBatch> negative{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CostCellBatch> colour_cells{rcs::ChannelMode::kQueued, 4};
  std::unique_ptr<ColourClassifier> classifier;
  std::unique_ptr<ClassifierColourStage> colour_stage;
  rcs::Nanos now = 0;
  std::uint64_t cycle = 0;
  bool ok = false;

  // With `colour`, BGR frames (turned grey for the matcher) and the colour classifier; `method`
  // picks the block or the semi-global matcher (stereo.toml [matcher] method).
  explicit Cycle(bool colour, MatcherMethod method = MatcherMethod::kBlock) {
    const int mode = colour ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE;
    const cv::Mat l = cv::imread(kFixtures + "aloeL.jpg", mode);
    const cv::Mat r = cv::imread(kFixtures + "aloeR.jpg", mode);
    if (l.empty() || r.empty())
      return;
    cv::Mat left, right;
    cv::resize(l, left, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
    cv::resize(r, right, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
    source = std::make_unique<MemorySource>(left, right);
    std::string error;
    if (!rectify.open(write_calibration(), error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return;
    }
    Sp1Config config;
    config.matcher.num_disparities = kDisparities;
    config.matcher.window_size = kWindow;
    config.matcher.method = method;
    if (method == MatcherMethod::kSemiGlobal)
      config.matcher.subpixel = SubpixelFit::kParabola;
    config.camera = rectify.camera();
    config.mount = {0.2, 0.0, 1.0, 0.0, 0.3, 0.0};  // 1 m up, pitched 17 degrees down
    node = std::make_unique<Sp1Node>("sp1_left", config, *source, rectify);
    if (!node->ready()) {
      std::fprintf(stderr, "sp1 node: %s\n", node->why());
      return;
    }
    node->bind_command(commands.reader());
    node->bind(pose.reader(), stereo.writer(), negative.writer());
    if (colour) {
      ColourModelConfig cc;
      cc.camera = {kWidth,
                   kHeight,
                   config.camera.focal_px,
                   config.camera.cx,
                   config.camera.cy,
                   config.mount.x_m,
                   config.mount.y_m,
                   config.mount.z_m,
                   config.mount.pitch_rad,
                   0.0};
      classifier = std::make_unique<ColourClassifier>(cc);
      colour_stage = std::make_unique<ClassifierColourStage>(*classifier);
      node->bind_colour(colour_stage.get(), colour_cells.writer());
    }
    commands.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
    msg::LocalPose p;
    p.valid = 1;
    p.yaw_rad = 0.5;
    pose.writer().write(p);
    ok = true;
  }
  void run() {
    node->run_cycle(rcs::CycleContext{now, 200 * rcs::kNanosPerMilli,
                                      now + 200 * rcs::kNanosPerMilli, cycle++});
    now += 200 * rcs::kNanosPerMilli;
  }
};

void bm_sp1_cycle(benchmark::State& state, bool colour, MatcherMethod method) {
  Cycle c(colour, method);
  if (!c.ok) {
    state.SkipWithError("fixtures or calibration missing");
    return;
  }
  for (auto _ : state)
    c.run();
  state.counters["cells"] = c.node->last_report().cells;
}

void print_cycle(int rounds, bool colour, MatcherMethod method = MatcherMethod::kBlock) {
  Cycle c(colour, method);
  if (!c.ok)
    return;
  c.run();  // warm-up
  double best = 1e30, total = 0.0;
  for (int i = 0; i < rounds; ++i) {
    const double t = cpu_ns([&] { c.run(); });
    best = std::min(best, t);
    total += t;
  }
  const Sp1FrameReport& r = c.node->last_report();
  const bool sgm = method == MatcherMethod::kSemiGlobal;
  std::printf(
      "sp1 cycle%s%s %dx%d, %d disparities, window %d: fastest %.2f ms, mean %.2f ms of %d "
      "(valid %.1f %%, %d points, %d obstacle, %d cells, %d negative, %d colour)\n",
      sgm ? " (semi-global matcher)" : "", colour ? " with colour" : "", kWidth, kHeight,
      kDisparities, kWindow, best / 1e6, total / rounds / 1e6, rounds, 100.0 * r.valid_fraction,
      r.points, r.labels.obstacle, r.cells, r.negative_cells, r.colour_cells);
  const char* tag = sgm ? (colour ? "sp1_cycle_sgm_colour" : "sp1_cycle_sgm")
                        : (colour ? "sp1_cycle_colour" : "sp1_cycle");
  std::printf(
      "%s share of the 200 ms (5 Hz) budget: %.1f %%, of the 66 ms (15 Hz) budget: %.1f %%\n", tag,
      100.0 * best / 200e6, 100.0 * best / 66.7e6);
  std::printf("ratio %s_vs_5hz_budget = %.2f (cycle/budget, lower is better)\n", tag, best / 200e6);
  std::printf("ratio %s_vs_15hz_budget = %.2f (cycle/budget, lower is better)\n", tag,
              best / 66.7e6);
  if (sgm)
    std::printf("target %s <= 28 ms per eye: %s\n", tag, best <= 28e6 ? "met" : "NOT met");
}

struct BadScore {
  double bad1 = 0.0, bad2 = 0.0;  // % of known-truth pixels (no disparity counts as bad)
  double bad1_valid = 0.0, bad2_valid = 0.0;  // % of known-truth pixels with a disparity
  double density = 0.0;                       // % of known-truth pixels with a disparity
};

// `disparity` is fixed point / 16; anything below 0 (OpenCV) or kInvalidDisparity (ours) is none.
BadScore score(const cv::Mat& disparity, const cv::Mat& truth, double units_per_pixel) {
  long known = 0, valid = 0, bad1 = 0, bad2 = 0, bad1v = 0, bad2v = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const int t = truth.at<std::uint8_t>(y, x);
      if (t == 0)
        continue;
      ++known;
      const std::int16_t d = disparity.at<std::int16_t>(y, x);
      if (d < 0) {
        ++bad1;
        ++bad2;
        continue;
      }
      ++valid;
      const double e = std::abs(d / 16.0 - t / units_per_pixel);
      bad1 += e > 1.0;
      bad2 += e > 2.0;
      bad1v += e > 1.0;
      bad2v += e > 2.0;
    }
  const auto pct = [](long part, long whole) {
    return 100.0 * static_cast<double>(part) / static_cast<double>(std::max(whole, 1L));
  };
  BadScore s;
  s.bad1 = pct(bad1, known);
  s.bad2 = pct(bad2, known);
  s.bad1_valid = pct(bad1v, valid);
  s.bad2_valid = pct(bad2v, valid);
  s.density = pct(valid, known);
  return s;
}

void print_accuracy(int rounds) {
  constexpr int kScale = 3;
  const cv::Mat lf = cv::imread(kFixtures + "aloeL.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat rf = cv::imread(kFixtures + "aloeR.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat tf = cv::imread(kFixtures + "aloeGT.png", cv::IMREAD_GRAYSCALE);
  if (lf.empty() || rf.empty() || tf.empty())
    return;
  const cv::Size size(lf.cols / kScale, lf.rows / kScale);
  cv::Mat left, right, truth;
  cv::resize(lf, left, size, 0, 0, cv::INTER_AREA);
  cv::resize(rf, right, size, 0, 0, cv::INTER_AREA);
  cv::resize(tf, truth, size, 0, 0, cv::INTER_NEAREST);

  MatcherParams params;
  params.num_disparities = kDisparities;
  params.window_size = kWindow;
  DisparityMatcher ours(size.width, size.height, params);
  cv::Mat ours_out(size, CV_16SC1);
  const GreyView l{left.data, left.cols, left.rows, static_cast<int>(left.step[0])};
  const GreyView r{right.data, right.cols, right.rows, static_cast<int>(right.step[0])};
  const DisparityView view{ours_out.ptr<std::int16_t>(), size.width, size.height,
                           static_cast<int>(ours_out.step[0] / 2)};

  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(kDisparities, kWindow);
  bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);
  bm->setPreFilterCap(31);
  bm->setTextureThreshold(10);
  bm->setUniquenessRatio(15);
  bm->setDisp12MaxDiff(1);
  bm->setSpeckleWindowSize(0);
  cv::Mat bm_out(size, CV_16SC1);
  // SGBM with OpenCV's usual smoothness penalties for one channel; its 5 px window is where
  // SGBM is normally run (its smoothness term does what a larger window does for block matching).
  constexpr int kSgbmWindow = 5;
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(
      0, kDisparities, kSgbmWindow, 8 * kSgbmWindow * kSgbmWindow, 32 * kSgbmWindow * kSgbmWindow,
      1, 31, 15, 0, 0, cv::StereoSGBM::MODE_SGBM);
  cv::Mat sgbm_out(size, CV_16SC1);

  double best[3] = {1e30, 1e30, 1e30};
  for (int i = 0; i < rounds; ++i) {
    best[0] = std::min(best[0], cpu_ns([&] { ours.match(l, r, view); }));
    best[1] = std::min(best[1], cpu_ns([&] { bm->compute(left, right, bm_out); }));
    best[2] = std::min(best[2], cpu_ns([&] { sgbm->compute(left, right, sgbm_out); }));
  }
  const BadScore s[3] = {score(ours_out, truth, kScale), score(bm_out, truth, kScale),
                         score(sgbm_out, truth, kScale)};
  const char* names[3] = {"ours", "StereoBM", "StereoSGBM"};
  std::printf("aloe %dx%d, %d disparities (truth = grey / %d); no disparity counts as bad:\n",
              size.width, size.height, kDisparities, kScale);
  for (int i = 0; i < 3; ++i)
    std::printf(
        "  %-10s bad-1 %5.1f %%  bad-2 %5.1f %%  density %5.1f %%  (of valid: bad-1 %5.1f %%, "
        "bad-2 %5.1f %%)  %.2f ms\n",
        names[i], s[i].bad1, s[i].bad2, s[i].density, s[i].bad1_valid, s[i].bad2_valid,
        best[i] / 1e6);
  std::printf("ratio aloe_ours_vs_stereo_bm = %.2f (time, ours/peer, lower is better)\n",
              best[0] / best[1]);
  std::printf("ratio aloe_ours_vs_stereo_sgbm = %.2f (time, ours/peer, lower is better)\n",
              best[0] / best[2]);
  std::printf("ratio aloe_bad2_ours_vs_stereo_bm = %.2f (bad-2, ours/peer, lower is better)\n",
              s[0].bad2 / std::max(s[1].bad2, 1e-9));
  std::printf("ratio aloe_bad2_ours_vs_stereo_sgbm = %.2f (bad-2, ours/peer, lower is better)\n",
              s[0].bad2 / std::max(s[2].bad2, 1e-9));
}

}  // namespace
}  // namespace traverse::perception

int main(int argc, char** argv) {
  using namespace traverse::perception;
  cv::setNumThreads(0);  // one core: the executive owns every thread
  benchmark::RegisterBenchmark("sp1_cycle_512x384", bm_sp1_cycle, false, MatcherMethod::kBlock)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("sp1_cycle_512x384_colour", bm_sp1_cycle, true,
                               MatcherMethod::kBlock)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("sp1_cycle_512x384_sgm", bm_sp1_cycle, false,
                               MatcherMethod::kSemiGlobal)
      ->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::fflush(stdout);
  std::printf("\n");
  print_cycle(20, false);
  print_cycle(20, true);
  print_cycle(20, false, MatcherMethod::kSemiGlobal);
  print_cycle(20, true, MatcherMethod::kSemiGlobal);
  print_accuracy(5);
  return 0;
}
