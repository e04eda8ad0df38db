// SP1 stereo: our block matcher (vector and scalar kernels) against OpenCV's StereoBM with the
// same parameters on the same 512x384 pair, Middlebury Aloe scaled from the test fixtures
// (DESIGN.md sections 3 and 10; docs/stereo.md). Prints time ratios from the fastest of
// interleaved calls (thread CPU time: all three run on this thread), and the heap allocations per
// call of each.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/stereo/disparity_matcher.hpp"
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
  std::vector<std::int16_t> out(static_cast<std::size_t>(kWidth) * kHeight);
  cv::Mat bm_out(kHeight, kWidth, CV_16SC1);
  const DisparityView view{out.data(), kWidth, kHeight, kWidth};
  double best[3] = {1e30, 1e30, 1e30};
  for (int i = 0; i < rounds; ++i) {
    best[0] =
        std::min(best[0], cpu_ns([&] { vector.match(view_of(in.left), view_of(in.right), view); }));
    best[1] =
        std::min(best[1], cpu_ns([&] { scalar.match(view_of(in.left), view_of(in.right), view); }));
    best[2] = std::min(best[2], cpu_ns([&] { bm->compute(in.left, in.right, bm_out); }));
  }
  std::printf(
      "fastest of %d interleaved calls: ours vector %.2f ms, ours scalar %.2f ms, "
      "StereoBM %.2f ms\n",
      rounds, best[0] / 1e6, best[1] / 1e6, best[2] / 1e6);
  std::printf("ratio stereo_vector_vs_stereo_bm = %.2f (ours/peer, lower is better)\n",
              best[0] / best[2]);
  std::printf("ratio stereo_scalar_vs_stereo_bm = %.2f (ours/peer, lower is better)\n",
              best[1] / best[2]);
  std::printf("ratio stereo_vector_vs_scalar = %.2f (vector/scalar, lower is better)\n",
              best[0] / best[1]);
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
  print_allocations();
  return 0;
}
