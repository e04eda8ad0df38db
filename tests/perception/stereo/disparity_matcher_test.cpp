// The block matcher on synthetic pairs with known disparities (paper section 3.1.1): a constant
// shift and a slanted (ground-plane-like) disparity come back within a quarter pixel; flat
// regions, repetitive texture and occluded pixels come back invalid; the vector kernel equals the
// scalar one bit for bit; match() allocates nothing. OpenCV-free: runs on every board.
#include "perception/stereo/disparity_matcher.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "tests/perception/stereo/synthetic_pairs.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::perception {
namespace {

using namespace test_pairs;

MatcherParams params_for(int num_disparities, int window) {
  MatcherParams p;
  p.num_disparities = num_disparities;
  p.window_size = window;
  return p;
}

double error_px(std::int16_t value, float truth) {
  return std::fabs(static_cast<double>(value) / kDisparityScale - truth);
}

// Counts valid pixels and the largest error against the truth over the matched area.
struct Score {
  int valid = 0;
  int matchable = 0;  // pixels with a full window and the full disparity range
  double max_error = 0.0;
};
Score score(const Pair& p, const Disparity& d, const DisparityMatcher& m) {
  Score s;
  const int r = m.params().window_size / 2;
  const int x_lo = m.params().min_disparity + m.params().num_disparities - 1 + r;
  for (int y = r; y < p.height - r; ++y) {
    for (int x = x_lo; x < p.width - r; ++x) {
      ++s.matchable;
      if (d.at(x, y) == kInvalidDisparity)
        continue;
      ++s.valid;
      s.max_error = std::max(s.max_error, error_px(d.at(x, y), p.truth[p.at(x, y)]));
    }
  }
  return s;
}

TEST(DisparityMatcher, ConstantShiftIsFoundWithinAQuarterPixel) {
  const Pair p = constant_pair(160, 120, 13);
  DisparityMatcher matcher(p.width, p.height, params_for(32, 9));
  ASSERT_TRUE(matcher.ready()) << matcher.why();
  Disparity out(p.width, p.height);
  MatchStats stats;
  ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), out.view(), &stats), MatchStatus::kOk);
  const Score s = score(p, out, matcher);
  std::printf("constant: %d of %d valid, max error %.3f px\n", s.valid, s.matchable, s.max_error);
  EXPECT_GT(s.valid, s.matchable * 95 / 100);
  EXPECT_LE(s.max_error, 0.25);
  EXPECT_EQ(stats.valid, s.valid);
  // Borders without a full window or the full range are invalid, never guessed.
  EXPECT_EQ(out.at(0, 60), kInvalidDisparity);
  EXPECT_EQ(out.at(31 + 4 - 1, 60), kInvalidDisparity);
  EXPECT_EQ(out.at(80, 3), kInvalidDisparity);
  EXPECT_EQ(out.at(p.width - 1, 60), kInvalidDisparity);
}

TEST(DisparityMatcher, SlantedDisparityIsFoundWithinAQuarterPixel) {
  const Pair p = slanted_pair(200, 150, 8.0, 20.0);
  MatcherParams params = params_for(32, 9);
  DisparityMatcher matcher(p.width, p.height, params);
  ASSERT_TRUE(matcher.ready()) << matcher.why();
  Disparity out(p.width, p.height);
  ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), out.view()), MatchStatus::kOk);
  const Score s = score(p, out, matcher);
  std::printf("slanted: %d of %d valid, max error %.3f px\n", s.valid, s.matchable, s.max_error);
  EXPECT_GT(s.valid, s.matchable * 90 / 100);
  EXPECT_LE(s.max_error, 0.25);

  // Sub-pixel refinement is what brings fractional disparities within a quarter pixel; the
  // parabola does it less well on SAD costs (printed for docs/stereo.md).
  params.subpixel = SubpixelFit::kNone;
  DisparityMatcher whole(p.width, p.height, params);
  ASSERT_EQ(whole.match(p.left_view(), p.right_view(), out.view()), MatchStatus::kOk);
  const Score w = score(p, out, whole);
  EXPECT_GT(w.max_error, 0.45);
  params.subpixel = SubpixelFit::kParabola;
  DisparityMatcher parabola(p.width, p.height, params);
  ASSERT_EQ(parabola.match(p.left_view(), p.right_view(), out.view()), MatchStatus::kOk);
  const Score q = score(p, out, parabola);
  std::printf("slanted: max error %.3f px whole pixels, %.3f parabola\n", w.max_error, q.max_error);
  EXPECT_LT(q.max_error, w.max_error);
}

TEST(DisparityMatcher, TexturelessRegionIsInvalid) {
  Pair p = constant_pair(160, 120, 10);
  // A flat grey patch on the surface, seen 10 px further left in the right image.
  for (int y = 40; y < 80; ++y) {
    for (int x = 70; x < 120; ++x) {
      p.left[p.at(x, y)] = 90;
      p.right[p.at(x - 10, y)] = 90;
    }
  }
  DisparityMatcher matcher(p.width, p.height, params_for(32, 9));
  Disparity out(p.width, p.height);
  MatchStats stats;
  ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), out.view(), &stats), MatchStatus::kOk);
  // Windows entirely inside the patch (the Sobel needs one more pixel) have no texture at all.
  int inside = 0;
  for (int y = 40 + 5; y < 80 - 5; ++y) {
    for (int x = 70 + 5; x < 120 - 5; ++x) {
      ++inside;
      EXPECT_EQ(out.at(x, y), kInvalidDisparity) << x << "," << y;
    }
  }
  EXPECT_GE(stats.low_texture, inside);
  // The textured surface around it still matches the right whole disparity (windows that are
  // partly flat have lopsided cost curves, so the sub-pixel part is looser there).
  const Score s = score(p, out, matcher);
  EXPECT_LT(s.max_error, 0.5);
  EXPECT_GT(s.valid, s.matchable / 2);
}

TEST(DisparityMatcher, RepetitiveTextureFailsTheUniquenessFilter) {
  // Vertical stripes with a period of 8 px: every 8th disparity matches equally well.
  Pair p(160, 100);
  for (int y = 0; y < p.height; ++y) {
    for (int x = 0; x < p.width; ++x) {
      p.left[p.at(x, y)] = static_cast<std::uint8_t>((x + 100) % 8 < 4 ? 60 : 190);
      p.right[p.at(x, y)] = static_cast<std::uint8_t>((x + 100 + 5) % 8 < 4 ? 60 : 190);
    }
  }
  DisparityMatcher matcher(p.width, p.height, params_for(32, 9));
  Disparity out(p.width, p.height);
  MatchStats stats;
  ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), out.view(), &stats), MatchStatus::kOk);
  EXPECT_EQ(stats.valid, 0);
  EXPECT_GT(stats.not_unique, 0);
}

TEST(DisparityMatcher, LeftRightCheckRemovesOccludedPixels) {
  const BoxScene scene{90, 150, 30, 90, 8, 24};
  const Pair p = box_pair(200, 120, scene);
  MatcherParams params = params_for(32, 9);
  params.uniqueness_ratio = 0;  // let the left-right check do the work here
  DisparityMatcher checked(p.width, p.height, params);
  params.lr_max_diff = -1;
  DisparityMatcher unchecked(p.width, p.height, params);
  Disparity with_check(p.width, p.height), without_check(p.width, p.height);
  MatchStats stats;
  ASSERT_EQ(checked.match(p.left_view(), p.right_view(), with_check.view(), &stats),
            MatchStatus::kOk);
  ASSERT_EQ(unchecked.match(p.left_view(), p.right_view(), without_check.view()), MatchStatus::kOk);

  const int r = params.window_size / 2;
  int occluded = 0, survived_check = 0, survived_no_check = 0, far_wrong = 0, far_valid = 0;
  for (int y = scene.y0 + r; y < scene.y1 - r; ++y) {
    for (int x = 40; x < p.width - r; ++x) {
      const float t = p.truth[p.at(x, y)];
      if (t == kOccluded) {
        ++occluded;
        survived_check += with_check.at(x, y) != kInvalidDisparity;
        survived_no_check += without_check.at(x, y) != kInvalidDisparity;
        continue;
      }
      // Away from the box's edges every window sees one surface, so every match is right.
      const bool near_edge =
          std::abs(x - scene.x0) <= r + (scene.fore - scene.back) || std::abs(x - scene.x1) <= r;
      if (near_edge || with_check.at(x, y) == kInvalidDisparity)
        continue;
      ++far_valid;
      far_wrong += error_px(with_check.at(x, y), t) > 0.25;
    }
  }
  std::printf("occluded band: %d pixels, %d valid with the check, %d without\n", occluded,
              survived_check, survived_no_check);
  ASSERT_EQ(occluded, (scene.fore - scene.back) * (scene.y1 - scene.y0 - 2 * r));
  EXPECT_GE(survived_no_check, occluded * 95 / 100);  // without it nearly every one is a guess
  EXPECT_LE(survived_check, occluded / 10);
  EXPECT_GT(stats.lr_inconsistent, 0);
  EXPECT_GT(far_valid, 1000);
  EXPECT_EQ(far_wrong, 0);
}

void expect_same(const MatchStats& a, const MatchStats& b) {
  EXPECT_EQ(a.valid, b.valid);
  EXPECT_EQ(a.low_texture, b.low_texture);
  EXPECT_EQ(a.not_unique, b.not_unique);
  EXPECT_EQ(a.lr_inconsistent, b.lr_inconsistent);
}

TEST(DisparityMatcher, VectorKernelEqualsScalarBitForBit) {
  const Pair pairs[] = {constant_pair(173, 91, 17), slanted_pair(211, 97, 3.0, 40.0),
                        box_pair(190, 100, {80, 140, 20, 80, 10, 30})};
  struct Setting {
    int min_d, nd, window, cap;
    SubpixelFit subpixel;
  };
  const Setting settings[] = {{0, 16, 5, 31, SubpixelFit::kEquiangular},
                              {0, 48, 9, 31, SubpixelFit::kParabola},
                              {5, 32, 15, 63, SubpixelFit::kEquiangular},
                              {2, 64, 21, 63, SubpixelFit::kNone}};
  for (const Pair& p : pairs) {
    for (const Setting& s : settings) {
      MatcherParams params = params_for(s.nd, s.window);
      params.min_disparity = s.min_d;
      params.prefilter_cap = s.cap;
      params.subpixel = s.subpixel;
      params.kernel = MatcherKernel::kScalar;
      DisparityMatcher matcher(p.width, p.height, params);
      ASSERT_TRUE(matcher.ready()) << matcher.why();
      Disparity scalar(p.width, p.height), vector(p.width, p.height);
      MatchStats a, b;
      ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), scalar.view(), &a), MatchStatus::kOk);
      matcher.set_kernel(MatcherKernel::kVector);
      ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), vector.view(), &b), MatchStatus::kOk);
      EXPECT_GT(a.valid, 0);
      expect_same(a, b);
      EXPECT_EQ(std::memcmp(scalar.data.data(), vector.data.data(), scalar.data.size() * 2), 0)
          << p.width << "x" << p.height << " nd " << s.nd << " window " << s.window;
    }
  }
}

// The vector kernel's filters are its own code (thresholds on biased costs, the right winners
// updated inside the fused row pass), so each filter setting is compared on its own; the widths
// are not multiples of 16, so the prefilter's vector body and scalar ends both run.
TEST(DisparityMatcher, VectorKernelEqualsScalarForEveryFilterSetting) {
  const Pair pairs[] = {box_pair(301, 70, {120, 200, 15, 55, 12, 40}),
                        slanted_pair(299, 64, 2.0, 60.0)};
  struct Setting {
    int nd, texture, uniqueness, lr;
  };
  const Setting settings[] = {{16, 0, 0, -1},   {32, 40, 0, 0},    {64, 10, 15, 1},
                              {96, 200, 50, 3}, {128, 10, 100, 1}, {256, 10, 5, 256}};
  for (const Pair& p : pairs) {
    for (const Setting& s : settings) {
      MatcherParams params = params_for(s.nd, 7);
      params.texture_threshold = s.texture;
      params.uniqueness_ratio = s.uniqueness;
      params.lr_max_diff = s.lr;
      params.kernel = MatcherKernel::kScalar;
      DisparityMatcher matcher(p.width, p.height, params);
      ASSERT_TRUE(matcher.ready()) << matcher.why();
      Disparity scalar(p.width, p.height), vector(p.width, p.height);
      MatchStats a, b;
      ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), scalar.view(), &a), MatchStatus::kOk);
      matcher.set_kernel(MatcherKernel::kVector);
      ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), vector.view(), &b), MatchStatus::kOk);
      expect_same(a, b);
      EXPECT_EQ(std::memcmp(scalar.data.data(), vector.data.data(), scalar.data.size() * 2), 0)
          << p.width << "x" << p.height << " nd " << s.nd << " texture " << s.texture
          << " uniqueness " << s.uniqueness << " lr " << s.lr;
    }
  }
}

TEST(DisparityMatcher, MatchAllocatesNothing) {
  ASSERT_TRUE(test::allocation_counting_active());
  const Pair p = slanted_pair(160, 120, 4.0, 20.0);
  for (MatcherKernel kernel : {MatcherKernel::kScalar, MatcherKernel::kVector}) {
    MatcherParams params = params_for(32, 9);
    params.kernel = kernel;
    DisparityMatcher matcher(p.width, p.height, params);
    Disparity out(p.width, p.height);
    MatchStats stats;
    const std::uint64_t n = test::allocations_in_steady_state(1, 5, [&] {
      ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), out.view(), &stats), MatchStatus::kOk);
    });
    EXPECT_EQ(n, 0u);
    EXPECT_GT(stats.valid, 0);
  }
}

TEST(DisparityMatcher, BadParametersAndSizesAreRefused) {
  MatcherParams p;
  p.num_disparities = 40;
  EXPECT_STREQ(check_matcher_params(p), "num_disparities must be a multiple of 16 in 16..256");
  p = MatcherParams{};
  p.window_size = 8;
  EXPECT_STREQ(check_matcher_params(p), "window_size must be odd, 5..21");
  p = MatcherParams{};
  p.window_size = 21;
  p.prefilter_cap = 63;
  EXPECT_EQ(check_matcher_params(p), nullptr);  // 2 * 63 * 441 = 55566 fits
  DisparityMatcher bad(160, 120, MatcherParams{.num_disparities = 20});
  EXPECT_FALSE(bad.ready());
  DisparityMatcher narrow(60, 120, MatcherParams{.num_disparities = 64});
  EXPECT_FALSE(narrow.ready());
  EXPECT_STREQ(narrow.why(), "image too small for the window and disparity range");

  const Pair pair = constant_pair(160, 120, 5);
  Disparity out(160, 120);
  EXPECT_EQ(bad.match(pair.left_view(), pair.right_view(), out.view()), MatchStatus::kNotReady);
  DisparityMatcher other(161, 120, MatcherParams{});
  EXPECT_EQ(other.match(pair.left_view(), pair.right_view(), out.view()),
            MatchStatus::kSizeMismatch);
}

}  // namespace
}  // namespace traverse::perception
