// The semi-global matcher on synthetic pairs with known disparities (paper section 3.1.1;
// docs/stereo.md): a constant shift comes back exactly, also in the leftmost columns where only
// part of the range can be searched; a slanted (ground-plane-like) disparity within half a pixel;
// the left-right check removes a box's occluded band; the speckle filter removes a blob smaller
// than its window and keeps it when switched off; the vector kernel (SSE2, NEON or plain lanes)
// equals the scalar reference bit for bit over scenes and parameter sets; match() allocates
// nothing. OpenCV-free: runs on every board, under qemu for aarch64 and armhf.
#include "perception/stereo/sgm_matcher.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "tests/perception/stereo/synthetic_pairs.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::perception {
namespace {

using namespace test_pairs;

MatcherParams sgm_params(int num_disparities) {
  MatcherParams p;
  p.method = MatcherMethod::kSemiGlobal;
  p.num_disparities = num_disparities;
  return p;
}

double error_px(std::int16_t value, float truth) {
  return std::fabs(static_cast<double>(value) / kDisparityScale - truth);
}

struct Score {
  int valid = 0;
  int counted = 0;
  double max_error = 0.0;
};

// Over columns x_lo .. width - 3 and rows 2 .. height - 3 (away from the census window's edge).
Score score(const Pair& p, const Disparity& d, int x_lo) {
  Score s;
  for (int y = 2; y < p.height - 2; ++y) {
    for (int x = x_lo; x < p.width - 2; ++x) {
      if (p.truth[p.at(x, y)] == kOccluded)
        continue;
      ++s.counted;
      if (d.at(x, y) == kInvalidDisparity)
        continue;
      ++s.valid;
      s.max_error = std::max(s.max_error, error_px(d.at(x, y), p.truth[p.at(x, y)]));
    }
  }
  return s;
}

TEST(SgmMatcher, ConstantShiftIsFoundExactlyUpToTheLeftEdge) {
  const Pair p = constant_pair(160, 120, 13);
  MatcherParams params = sgm_params(32);
  params.subpixel = SubpixelFit::kNone;
  SgmMatcher matcher(p.width, p.height, params);
  ASSERT_TRUE(matcher.ready()) << matcher.why();
  Disparity out(p.width, p.height);
  MatchStats stats;
  ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), out.view(), &stats), MatchStatus::kOk);
  // Columns 13..30 can search only disparities 0..x: the true 13 is among them.
  const Score edge = score(p, out, 13 + 2);
  std::printf("constant: %d of %d valid from column 15, max error %.3f px; %d not unique, %d lr\n",
              edge.valid, edge.counted, edge.max_error, stats.not_unique, stats.lr_inconsistent);
  EXPECT_GT(edge.valid, edge.counted * 98 / 100);
  EXPECT_EQ(edge.max_error, 0.0);
  EXPECT_EQ(stats.valid, [&] {
    int n = 0;
    for (std::int16_t v : out.data)
      n += v != kInvalidDisparity;
    return n;
  }());
  // Left of column 13 the right camera does not see the surface: no true match exists.
  int guessed = 0;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < 13; ++x)
      guessed += out.at(x, y) != kInvalidDisparity;
  EXPECT_LT(guessed, 13 * p.height / 10);
}

TEST(SgmMatcher, SlantedDisparityIsFoundWithinHalfAPixel) {
  const Pair p = slanted_pair(200, 150, 8.0, 20.0);
  for (SubpixelFit fit : {SubpixelFit::kParabola, SubpixelFit::kEquiangular}) {
    MatcherParams params = sgm_params(32);
    params.subpixel = fit;
    SgmMatcher matcher(p.width, p.height, params);
    Disparity out(p.width, p.height);
    ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), out.view()), MatchStatus::kOk);
    const Score s = score(p, out, 24);
    double sum = 0.0;
    int within_half = 0;
    for (int y = 2; y < p.height - 2; ++y) {
      for (int x = 24; x < p.width - 2; ++x) {
        if (out.at(x, y) == kInvalidDisparity)
          continue;
        const double e = error_px(out.at(x, y), p.truth[p.at(x, y)]);
        sum += e;
        within_half += e <= 0.5;
      }
    }
    std::printf("slanted (%s): %d of %d valid, %d within 0.5 px, max error %.3f px, mean %.3f\n",
                fit == SubpixelFit::kParabola ? "parabola" : "equiangular", s.valid, s.counted,
                within_half, s.max_error, sum / s.valid);
    EXPECT_GT(s.valid, s.counted * 95 / 100);
    EXPECT_GT(within_half, s.valid * 95 / 100);
    EXPECT_LE(s.max_error, 1.0);  // no pixel a whole disparity off
    EXPECT_LT(sum / s.valid, 0.2);
  }
}

TEST(SgmMatcher, LeftRightCheckRemovesTheOccludedBand) {
  const BoxScene scene{90, 150, 30, 90, 8, 24};
  const Pair p = box_pair(200, 120, scene);
  MatcherParams params = sgm_params(32);
  params.uniqueness_ratio = 0;  // let the left-right check do the work here
  params.sgm_speckle_window = 0;
  SgmMatcher checked(p.width, p.height, params);
  params.lr_max_diff = -1;
  SgmMatcher unchecked(p.width, p.height, params);
  Disparity with_check(p.width, p.height), without_check(p.width, p.height);
  MatchStats stats;
  ASSERT_EQ(checked.match(p.left_view(), p.right_view(), with_check.view(), &stats),
            MatchStatus::kOk);
  ASSERT_EQ(unchecked.match(p.left_view(), p.right_view(), without_check.view()), MatchStatus::kOk);
  int occluded = 0, survived_check = 0, survived_no_check = 0, far_valid = 0, far_wrong = 0;
  for (int y = scene.y0 + 2; y < scene.y1 - 2; ++y) {
    for (int x = 40; x < p.width - 2; ++x) {
      const float t = p.truth[p.at(x, y)];
      if (t == kOccluded) {
        ++occluded;
        survived_check += with_check.at(x, y) != kInvalidDisparity;
        survived_no_check += without_check.at(x, y) != kInvalidDisparity;
        continue;
      }
      const bool near_edge =
          std::abs(x - scene.x0) <= 2 + (scene.fore - scene.back) || std::abs(x - scene.x1) <= 2;
      if (near_edge || with_check.at(x, y) == kInvalidDisparity)
        continue;
      ++far_valid;
      far_wrong += error_px(with_check.at(x, y), t) > 0.5;
    }
  }
  std::printf("occluded band: %d pixels, %d valid with the check, %d without\n", occluded,
              survived_check, survived_no_check);
  EXPECT_GE(survived_no_check, occluded * 85 / 100);  // without it nearly all are guesses
  EXPECT_LE(survived_check, occluded / 10);
  EXPECT_GT(stats.lr_inconsistent, 0);
  EXPECT_GT(far_valid, 6000);
  EXPECT_EQ(far_wrong, 0);
}

TEST(SgmMatcher, SpeckleFilterRemovesRegionsSmallerThanItsWindow) {
  // A 6 x 6 patch 16 px in front of the wall: 36 pixels, fewer than the window's 100.
  const BoxScene scene{100, 106, 50, 56, 8, 24};
  const Pair p = box_pair(200, 120, scene);
  MatcherParams params = sgm_params(32);
  params.sgm_p1 = 3;  // light smoothing, so that the matcher keeps most of so small a patch
  params.sgm_p2 = 40;
  params.sgm_speckle_window = 0;
  SgmMatcher unfiltered(p.width, p.height, params);
  params.sgm_speckle_window = 100;
  SgmMatcher filtered(p.width, p.height, params);
  Disparity a(p.width, p.height), b(p.width, p.height);
  MatchStats sa, sb;
  ASSERT_EQ(unfiltered.match(p.left_view(), p.right_view(), a.view(), &sa), MatchStatus::kOk);
  ASSERT_EQ(filtered.match(p.left_view(), p.right_view(), b.view(), &sb), MatchStatus::kOk);
  int patch_a = 0, patch_b = 0;
  for (int y = scene.y0; y < scene.y1; ++y) {
    for (int x = scene.x0; x < scene.x1; ++x) {
      patch_a += a.at(x, y) != kInvalidDisparity && error_px(a.at(x, y), 24.0F) <= 1.0;
      patch_b += b.at(x, y) != kInvalidDisparity && error_px(b.at(x, y), 24.0F) <= 1.0;
    }
  }
  std::printf("patch: %d of 36 found unfiltered, %d kept filtered, %d speckle pixels removed\n",
              patch_a, patch_b, sb.speckles);
  EXPECT_GE(patch_a, 16);  // the matcher sees the patch...
  EXPECT_EQ(patch_b, 0);   // ...and the filter removes it
  EXPECT_EQ(sa.speckles, 0);
  EXPECT_GE(sb.speckles, patch_a);
  EXPECT_EQ(sb.valid, sa.valid - sb.speckles);
}

void expect_same(const MatchStats& a, const MatchStats& b) {
  EXPECT_EQ(a.valid, b.valid);
  EXPECT_EQ(a.not_unique, b.not_unique);
  EXPECT_EQ(a.lr_inconsistent, b.lr_inconsistent);
  EXPECT_EQ(a.speckles, b.speckles);
}

TEST(SgmMatcher, VectorKernelEqualsScalarBitForBit) {
  const Pair pairs[] = {constant_pair(173, 91, 17), slanted_pair(211, 67, 3.0, 40.0),
                        box_pair(190, 70, {80, 140, 20, 50, 10, 30})};
  struct Setting {
    int min_d, nd, p1, p2, gradient, uniqueness, lr, speckle;
    SubpixelFit subpixel;
  };
  const Setting settings[] = {
      {0, 32, 3, 40, 16, 15, 1, 100, SubpixelFit::kParabola},
      {0, 48, 8, 115, 0, 0, -1, 0, SubpixelFit::kEquiangular},
      {5, 32, 1, 1, 255, 50, 0, 20, SubpixelFit::kNone},
      {2, 64, 50, 115, 4, 40, 3, 100, SubpixelFit::kParabola},
      {0, 128, 3, 60, 16, 10, 256, 0, SubpixelFit::kParabola},
  };
  int compared = 0;
  for (const Pair& p : pairs) {
    for (const Setting& s : settings) {
      for (const int paths : {3, 5}) {
        MatcherParams params = sgm_params(s.nd);
        params.sgm_paths = paths;
        params.min_disparity = s.min_d;
        params.sgm_p1 = s.p1;
        params.sgm_p2 = s.p2;
        params.sgm_p2_gradient = s.gradient;
        params.uniqueness_ratio = s.uniqueness;
        params.lr_max_diff = s.lr;
        params.sgm_speckle_window = s.speckle;
        params.subpixel = s.subpixel;
        params.kernel = MatcherKernel::kScalar;
        SgmMatcher matcher(p.width, p.height, params);
        ASSERT_TRUE(matcher.ready()) << matcher.why();
        Disparity scalar(p.width, p.height), vector(p.width, p.height);
        MatchStats a, b;
        ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), scalar.view(), &a),
                  MatchStatus::kOk);
        EXPECT_GT(a.valid, 0) << p.width << "x" << p.height << " nd " << s.nd;
        matcher.set_kernel(MatcherKernel::kVector);
        // SSE2 / NEON / plain lanes, then (x86-64 CPUs that have it) AVX2.
        for (bool avx2 : {false, true}) {
          if (matcher.set_avx2(avx2) != avx2)
            continue;
          ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), vector.view(), &b),
                    MatchStatus::kOk);
          expect_same(a, b);
          EXPECT_EQ(std::memcmp(scalar.data.data(), vector.data.data(), scalar.data.size() * 2), 0)
              << p.width << "x" << p.height << " min_d " << s.min_d << " nd " << s.nd << " p1 "
              << s.p1 << " p2 " << s.p2 << " paths " << paths << " avx2 " << avx2;
          ++compared;
        }
      }
    }
  }
  std::printf("%d vector runs compared with the scalar reference (AVX2: %s)\n", compared,
              SgmMatcher(64, 32, sgm_params(16)).set_avx2(true) ? "yes" : "not on this CPU");
  EXPECT_GE(compared, 30);
}

TEST(SgmMatcher, MatchAllocatesNothing) {
  ASSERT_TRUE(test::allocation_counting_active());
  const Pair p = slanted_pair(160, 120, 4.0, 20.0);
  for (MatcherKernel kernel : {MatcherKernel::kScalar, MatcherKernel::kVector}) {
    MatcherParams params = sgm_params(32);
    params.kernel = kernel;
    SgmMatcher matcher(p.width, p.height, params);
    Disparity out(p.width, p.height);
    MatchStats stats;
    const std::uint64_t n = test::allocations_in_steady_state(1, 5, [&] {
      ASSERT_EQ(matcher.match(p.left_view(), p.right_view(), out.view(), &stats), MatchStatus::kOk);
    });
    EXPECT_EQ(n, 0u);
    EXPECT_GT(stats.valid, 0);
  }
}

TEST(SgmMatcher, BadParametersAndSizesAreRefused) {
  MatcherParams p = sgm_params(64);
  p.sgm_p2 = 116;
  EXPECT_STREQ(check_matcher_params(p), "sgm_p2 must be in sgm_p1..115 (8-bit path costs)");
  p = sgm_params(64);
  p.sgm_p1 = 10;
  p.sgm_p2 = 9;
  EXPECT_STREQ(check_matcher_params(p), "sgm_p2 must be in sgm_p1..115 (8-bit path costs)");
  p = sgm_params(64);
  p.sgm_p1 = 0;
  EXPECT_STREQ(check_matcher_params(p), "sgm_p1 must be in 1..50");
  p = sgm_params(64);
  p.sgm_speckle_range = 17;
  EXPECT_STREQ(check_matcher_params(p), "sgm_speckle_range must be in 0..16");
  SgmMatcher bad(160, 120, sgm_params(20));
  EXPECT_FALSE(bad.ready());
  MatcherParams far = sgm_params(16);
  far.min_disparity = 200;
  SgmMatcher narrow(160, 120, far);
  EXPECT_FALSE(narrow.ready());
  EXPECT_STREQ(narrow.why(), "image too small for the census window and disparity range");

  const Pair pair = constant_pair(160, 120, 5);
  Disparity out(160, 120);
  EXPECT_EQ(bad.match(pair.left_view(), pair.right_view(), out.view()), MatchStatus::kNotReady);
  SgmMatcher other(161, 120, sgm_params(64));
  EXPECT_EQ(other.match(pair.left_view(), pair.right_view(), out.view()),
            MatchStatus::kSizeMismatch);
}

}  // namespace
}  // namespace traverse::perception
