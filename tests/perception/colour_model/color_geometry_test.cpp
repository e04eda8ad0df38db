// Flat-world geometry and the reduced image of the colour classifier (paper section 3.1.2): the
// trapezoid of a known camera with corners computed by hand, the polygon raster, rays to the
// ground, the horizon, cell placement in the local frame, and 128 x 96 area averaging.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "perception/colour_model/colour_classifier.hpp"
#include "perception/colour_model/ground_projection.hpp"
#include "perception/colour_model/image_reduce.hpp"

namespace traverse::perception {
namespace {

constexpr double kPi = std::numbers::pi;

// 45 degrees down from 1 m: the optical axis meets the ground 1 m ahead, so every corner of the
// ground area projects to numbers a reader can check with a pencil.
GroundCamera camera_45() {
  GroundCamera c;
  c.width = 640;
  c.height = 480;
  c.focal_px = 400.0;
  c.cx = 319.5;
  c.cy = 239.5;
  c.z_m = 1.0;
  c.pitch_rad = kPi / 4.0;
  return c;
}

TEST(GroundTrapezoid, CornersOfAKnownCameraByHand) {
  // Ground point (X, Y, 0) seen from (0, 0, 1) pitched 45 degrees: depth (X + 1) / sqrt(2),
  // u = cx - f Y sqrt(2) / (X + 1), v = cy + f (1 - X) / (X + 1).
  const GroundArea area{1.0, 2.0, 1.0};
  std::array<PixelPoint, 4> corners{};
  RowSpans spans;
  ASSERT_TRUE(ground_trapezoid(camera_45(), area, corners, spans));
  const double near_half = 400.0 * 0.5 * std::sqrt(2.0) / 2.0;  // 141.421356
  const double far_half = 400.0 * 0.5 * std::sqrt(2.0) / 4.0;   // 70.710678
  EXPECT_NEAR(corners[0].u, 319.5 - near_half, 1e-9);           // near left
  EXPECT_NEAR(corners[0].v, 239.5, 1e-9);
  EXPECT_NEAR(corners[1].u, 319.5 + near_half, 1e-9);  // near right
  EXPECT_NEAR(corners[1].v, 239.5, 1e-9);
  EXPECT_NEAR(corners[2].u, 319.5 + far_half, 1e-9);  // far right
  EXPECT_NEAR(corners[2].v, 239.5 - 200.0, 1e-9);
  EXPECT_NEAR(corners[3].u, 319.5 - far_half, 1e-9);  // far left
  EXPECT_NEAR(corners[3].v, 39.5, 1e-9);

  // Rows whose centres lie in [39.5, 239.5): 40..239.
  EXPECT_EQ(spans.y0, 40);
  EXPECT_EQ(spans.y1, 240);
  // Row 40: left edge at 248.789322 - 0.5 * 70.710678 / 200 = 248.61, right at 390.39.
  EXPECT_EQ(spans.begin[40], 249);
  EXPECT_EQ(spans.end[40], 391);
  // Row 239: 248.789322 - 199.5 * 0.353553 = 178.26 and 460.74.
  EXPECT_EQ(spans.begin[239], 179);
  EXPECT_EQ(spans.end[239], 461);
  // Area of the trapezoid: 200 rows x mean width (141.42 + 282.84) / 2 = 42426 pixels.
  EXPECT_NEAR(spans.pixel_count(), 42426, 200);
}

TEST(GroundTrapezoid, BehindTheCameraIsRefused) {
  GroundCamera c = camera_45();
  c.x_m = 5.0;  // camera ahead of the whole area, looking forward: corners are behind it
  c.pitch_rad = 0.0;
  std::array<PixelPoint, 4> corners{};
  RowSpans spans;
  EXPECT_FALSE(ground_trapezoid(c, GroundArea{1.0, 2.0, 1.0}, corners, spans));
  EXPECT_TRUE(spans.empty());
}

TEST(PolygonRaster, RectangleAndSharedEdges) {
  const PixelPoint a[4] = {{10, 10}, {20, 10}, {20, 15}, {10, 15}};
  const PixelPoint b[4] = {{20, 10}, {30, 10}, {30, 15}, {20, 15}};
  RowSpans sa, sb;
  rasterise_convex_polygon(a, 4, 640, 480, sa);
  rasterise_convex_polygon(b, 4, 640, 480, sb);
  EXPECT_EQ(sa.y0, 10);
  EXPECT_EQ(sa.y1, 15);
  EXPECT_EQ(sa.pixel_count(), 50);
  EXPECT_EQ(sa.begin[12], 10);
  EXPECT_EQ(sa.end[12], 20);
  EXPECT_EQ(sb.begin[12], 20);  // the shared edge x = 20 belongs to b only
  EXPECT_EQ(sb.pixel_count(), 50);
}

TEST(PolygonRaster, ClippedToTheImage) {
  const PixelPoint a[4] = {{-50, -50}, {700, -50}, {700, 600}, {-50, 600}};
  RowSpans s;
  rasterise_convex_polygon(a, 4, 640, 480, s);
  EXPECT_EQ(s.y0, 0);
  EXPECT_EQ(s.y1, 480);
  EXPECT_EQ(s.pixel_count(), 640 * 480);
}

TEST(PixelToGround, RaysMeetTheGroundWhereTheCornersCameFrom) {
  const GroundCamera c = camera_45();
  GroundPoint g;
  ASSERT_TRUE(pixel_to_ground(c, 319.5, 239.5, 10.0, g));
  EXPECT_NEAR(g.x, 1.0, 1e-12);
  EXPECT_NEAR(g.y, 0.0, 1e-12);
  ASSERT_TRUE(pixel_to_ground(c, 319.5, 39.5, 10.0, g));
  EXPECT_NEAR(g.x, 3.0, 1e-12);
  ASSERT_TRUE(pixel_to_ground(c, 319.5 - 141.42135623730951, 239.5, 10.0, g));
  EXPECT_NEAR(g.x, 1.0, 1e-12);
  EXPECT_NEAR(g.y, 0.5, 1e-12);
  EXPECT_FALSE(pixel_to_ground(c, 319.5, 39.5, 2.0, g));      // beyond the range
  EXPECT_FALSE(pixel_to_ground(c, 319.5, -200.0, 100.0, g));  // above the horizon
}

TEST(Horizon, CameraPitchAndVehiclePitch) {
  const GroundCamera c = camera_45();
  EXPECT_NEAR(horizon_row(c, 0.0), 239.5 - 400.0, 1e-9);
  EXPECT_NEAR(horizon_row(c, kPi / 4.0), 239.5, 1e-9);  // nose up 45 degrees: level camera
  GroundCamera level = c;
  level.pitch_rad = std::atan(0.25);
  EXPECT_NEAR(horizon_row(level, 0.0), 139.5, 1e-9);
}

TEST(GroundCells, PlacedInTheLocalFrameAndAveraged) {
  GroundCamera c = camera_45();
  c.cx = 322.0;  // centre of reduced column 64 (full columns 320..324)
  c.cy = 242.0;  // centre of reduced row 48 (full rows 240..244)
  GroundCellPlacer placer(c, 10.0);
  GroundPoint p;
  ASSERT_TRUE(placer.ground_point(64, 48, p));
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 0.0, 1e-12);
  // Column 50 is centred on full column 252: 70 px left, ray (cos45, 0.175, -sin45) from 1 m.
  ASSERT_TRUE(placer.ground_point(50, 48, p));
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 0.175 * std::sqrt(2.0), 1e-12);
  // Top row, centred on full row 2: 240 px above the axis, tan(45 deg - atan(0.6)) = 0.25, so
  // the ray meets the ground 4 m ahead; a 3 m range leaves it out.
  ASSERT_TRUE(placer.ground_point(64, 0, p));
  EXPECT_NEAR(p.x, 4.0, 1e-12);
  EXPECT_FALSE(GroundCellPlacer(c, 3.0).ground_point(64, 0, p));

  msg::LocalPose pose;
  pose.x_m = 10.05;
  pose.y_m = 5.05;
  pose.yaw_rad = kPi / 2.0;  // facing +y: vehicle x becomes local y, vehicle y becomes local -x
  std::array<std::uint8_t, kReducedPixels> costs{};
  costs.fill(100);
  costs[48 * kReducedWidth + 64] = 200;
  auto batch = std::make_unique<msg::CostCellBatch>();
  placer.place(costs, pose, *batch);
  EXPECT_EQ(batch->source, msg::CostSource::kColour);
  EXPECT_EQ(batch->frame, msg::MapFrame::kLocal);
  ASSERT_GT(batch->count, 0);

  // Count independently which reduced pixels land in the cells of (10.05, 6.05) and
  // (10.05 - 0.2475, 6.05): cells (50, 30) and (49, 30), centres (10.1, 6.1) and (9.9, 6.1).
  int in_a = 0, in_b = 0;
  for (int v = 0; v < kReducedHeight; ++v) {
    for (int u = 0; u < kReducedWidth; ++u) {
      GroundPoint g;
      if (!placer.ground_point(u, v, g))
        continue;
      const double lx = pose.x_m - g.y, ly = pose.y_m + g.x;
      const int ix = static_cast<int>(std::floor(lx / 0.2));
      const int iy = static_cast<int>(std::floor(ly / 0.2));
      in_a += (ix == 50 && iy == 30) ? 1 : 0;
      in_b += (ix == 49 && iy == 30) ? 1 : 0;
    }
  }
  const msg::CostCell* a = nullptr;
  const msg::CostCell* b = nullptr;
  for (int i = 0; i < batch->count; ++i) {
    const msg::CostCell& cell = batch->cells[i];
    if (std::fabs(cell.x_m - 10.1F) < 1e-4F && std::fabs(cell.y_m - 6.1F) < 1e-4F)
      a = &cell;
    if (std::fabs(cell.x_m - 9.9F) < 1e-4F && std::fabs(cell.y_m - 6.1F) < 1e-4F)
      b = &cell;
  }
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  ASSERT_GT(in_a, 1);
  ASSERT_LT(in_a, 255);
  EXPECT_EQ(a->evidence, in_a);
  EXPECT_EQ(b->evidence, std::min(in_b, 255));
  // One pixel of 200 among in_a - 1 of 100: the rounded mean.
  EXPECT_EQ(a->cost, (100 * (in_a - 1) + 200 + in_a / 2) / in_a);
  EXPECT_EQ(b->cost, 100);
  // Every cell of the batch is on the 0.2 m lattice and unique.
  for (int i = 0; i < batch->count; ++i) {
    const double fx = batch->cells[i].x_m / 0.2 - 0.5, fy = batch->cells[i].y_m / 0.2 - 0.5;
    EXPECT_NEAR(fx, std::round(fx), 1e-3);
    EXPECT_NEAR(fy, std::round(fy), 1e-3);
  }
}

// A hedge seen from afar: the column of obstacle-coloured pixels above its base. Each pixel on its
// own flat-ground point smears the hedge out to the range limit behind it; standing upright, the
// whole run lands where its lowest pixel meets the ground, and the ground above it starts anew.
TEST(GroundCells, UprightObstaclesGoToTheirBase) {
  GroundCamera c = camera_45();
  c.cx = 322.0;  // centre of reduced column 64
  constexpr int kColumn = 64, kBaseRow = 40, kTopRow = 5;
  std::array<std::uint8_t, kReducedPixels> costs{};
  for (int v = kTopRow; v <= kBaseRow; ++v)
    costs[v * kReducedWidth + kColumn] = 250;
  msg::LocalPose pose;  // at the origin, facing +x: vehicle and local frames are one
  GroundPoint base, top;
  GroundCellPlacer flat(c, 10.0), upright(c, 10.0, 150);
  ASSERT_TRUE(upright.ground_point(kColumn, kBaseRow, base));
  ASSERT_TRUE(upright.ground_point(kColumn, kTopRow, top));
  ASSERT_GT(top.x, base.x + 1.0);
  // The farthest cell with any cost, and the cost of the base's cell.
  const auto place = [&](GroundCellPlacer& placer, double& farthest, int& base_cost) {
    auto batch = std::make_unique<msg::CostCellBatch>();
    placer.place(costs, pose, *batch);
    farthest = 0.0;
    base_cost = -1;
    for (int i = 0; i < batch->count; ++i) {
      const msg::CostCell& cell = batch->cells[i];
      if (cell.cost > 0)
        farthest = std::max(farthest, static_cast<double>(cell.x_m));
      if (std::floor(cell.x_m / 0.2) == std::floor(base.x / 0.2) &&
          std::floor(cell.y_m / 0.2) == std::floor(base.y / 0.2))
        base_cost = cell.cost;  // cell centres lie inside their cell
    }
  };
  double farthest = 0.0;
  int base_cost = 0;
  place(flat, farthest, base_cost);
  EXPECT_GT(farthest, top.x - 0.2);  // smeared out to the top pixel's ground point
  place(upright, farthest, base_cost);
  EXPECT_LT(farthest, base.x + 0.2);  // nothing behind the base
  // The base cell averages the run's 36 pixels of 250 with the ground pixels that fall there.
  const auto same_cell = [&](const GroundPoint& g) {
    return std::floor(g.x / 0.2) == std::floor(base.x / 0.2) &&
           std::floor(g.y / 0.2) == std::floor(base.y / 0.2);
  };
  const int run = kBaseRow - kTopRow + 1;
  int pixels = run;  // and the ground pixels outside the run whose own point is in the base cell
  for (int v = 0; v < kReducedHeight; ++v) {
    for (int u = 0; u < kReducedWidth; ++u) {
      GroundPoint g;
      const bool in_run = u == kColumn && v >= kTopRow && v <= kBaseRow;
      pixels += !in_run && upright.ground_point(u, v, g) && same_cell(g) ? 1 : 0;
    }
  }
  EXPECT_EQ(base_cost, (run * 250 + pixels / 2) / pixels);
  // The ground above the run is placed on its own again: a low-cost top row ends the run.
  costs[(kTopRow - 1) * kReducedWidth + kColumn] = 0;
  costs[(kTopRow - 2) * kReducedWidth + kColumn] = 250;
  GroundPoint above;
  ASSERT_TRUE(upright.ground_point(kColumn, kTopRow - 2, above));
  place(upright, farthest, base_cost);
  EXPECT_GT(farthest, above.x - 0.2);
}

TEST(GroundTrapezoid, WorldModelObstaclesProjectedIntoIt) {
  const GroundCamera c = camera_45();
  std::array<PixelPoint, 4> corners{};
  RowSpans spans;
  ASSERT_TRUE(ground_trapezoid(c, GroundArea{1.0, 2.0, 1.0}, corners, spans));
  msg::LocalPose pose;
  pose.x_m = 10.0;
  pose.y_m = 5.0;
  pose.yaw_rad = kPi / 2.0;  // vehicle (x, y) is local (10 - y, 5 + x)
  auto cell = [](float x, float y, float h, std::uint8_t cost) {
    msg::CostCell out;
    out.x_m = x;
    out.y_m = y;
    out.height_m = h;
    out.cost = cost;
    return out;
  };
  const msg::CostCell ahead = cell(10.0F, 7.0F, 0.0F, 250);    // vehicle (2, 0): in the area
  const msg::CostCell aside = cell(7.0F, 7.0F, 0.0F, 250);     // vehicle (2, 3): 3 m to the left
  const msg::CostCell behind = cell(10.0F, 4.0F, 0.3F, 250);   // behind the vehicle
  const msg::CostCell low_cost = cell(10.0F, 7.0F, 0.0F, 40);  // in the area but not an obstacle
  // Vehicle (0.8, 0): its foot is in front of the near edge (v = 239.5 + 400 * 0.2 / 1.8 = 284),
  // but a 0.5 m top projects up into the trapezoid (v = 239.5 - 400 * 0.3 / 1.3 = 147.2).
  const msg::CostCell tall_near = cell(10.0F, 5.8F, 0.5F, 250);
  const msg::CostCell flat_near = cell(10.0F, 5.8F, 0.0F, 250);
  auto test = [&](const msg::CostCell& one) {
    return obstacles_in_trapezoid(c, spans, pose, std::span<const msg::CostCell>(&one, 1), 200);
  };
  EXPECT_TRUE(test(ahead));
  EXPECT_FALSE(test(aside));
  EXPECT_FALSE(test(behind));
  EXPECT_FALSE(test(low_cost));
  EXPECT_TRUE(test(tall_near));
  EXPECT_FALSE(test(flat_near));
  const msg::CostCell several[] = {aside, low_cost, ahead};
  EXPECT_TRUE(obstacles_in_trapezoid(c, spans, pose, several, 200));
  EXPECT_FALSE(obstacles_in_trapezoid(c, spans, pose, std::span(several, 2), 200));
}

std::vector<std::uint8_t> image_of(int w, int h, auto&& colour_at) {
  std::vector<std::uint8_t> data(static_cast<std::size_t>(w) * h * 3);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::array<std::uint8_t, 3> c = colour_at(u, v);
      std::copy(c.begin(), c.end(), &data[(static_cast<std::size_t>(v) * w + u) * 3]);
    }
  }
  return data;
}

TEST(ReduceImage, ConstantImageStaysConstant) {
  for (const auto& [w, h] : {std::pair{640, 480}, std::pair{200, 150}}) {
    auto data = image_of(w, h, [](int, int) { return std::array<std::uint8_t, 3>{10, 20, 30}; });
    auto out = std::make_unique<ReducedImage>();
    ASSERT_TRUE(reduce_image(BgrView{data.data(), w, h, 3 * w}, *out));
    for (int i = 0; i < kReducedPixels; ++i) {
      ASSERT_EQ(out->bgr[3 * i], 10);
      ASSERT_EQ(out->bgr[3 * i + 1], 20);
      ASSERT_EQ(out->bgr[3 * i + 2], 30);
    }
  }
}

TEST(ReduceImage, TwoColoursExactly) {
  const std::array<std::uint8_t, 3> a{0, 0, 0}, b{250, 100, 50};
  // Halves: reduced columns 0..63 are a, 64..127 are b.
  auto halves = image_of(640, 480, [&](int u, int) { return u < 320 ? a : b; });
  auto out = std::make_unique<ReducedImage>();
  ASSERT_TRUE(reduce_image(BgrView{halves.data(), 640, 480, 1920}, *out));
  EXPECT_EQ(out->pixel(63, 50)[0], 0);
  EXPECT_EQ(out->pixel(64, 50)[0], 250);
  EXPECT_EQ(out->pixel(64, 50)[1], 100);
  // A one-pixel checkerboard: each 5 x 5 block holds 13 of one colour and 12 of the other.
  // Blocks at even (i + j) start on a: B = (12 * 250 + 12) / 25 = 120 (3012 / 25 = 120.48).
  auto checker = image_of(640, 480, [&](int u, int v) { return (u + v) % 2 == 0 ? a : b; });
  ASSERT_TRUE(reduce_image(BgrView{checker.data(), 640, 480, 1920}, *out));
  const std::uint8_t even[3] = {120, 48, 24}, odd[3] = {130, 52, 26};  // 13 * (250, 100, 50) + 12
  for (int v = 0; v < kReducedHeight; ++v) {
    for (int u = 0; u < kReducedWidth; ++u) {
      const std::uint8_t* expect = (u + v) % 2 == 0 ? even : odd;
      for (int ch = 0; ch < 3; ++ch)
        ASSERT_EQ(out->pixel(u, v)[ch], expect[ch]) << u << "," << v << " channel " << ch;
    }
  }
  // A stride wider than the row is honoured.
  std::vector<std::uint8_t> padded(static_cast<std::size_t>(480) * 2000, 77);
  for (int v = 0; v < 480; ++v)
    std::copy_n(&halves[static_cast<std::size_t>(v) * 1920], 1920, &padded[v * 2000]);
  ASSERT_TRUE(reduce_image(BgrView{padded.data(), 640, 480, 2000}, *out));
  EXPECT_EQ(out->pixel(127, 95)[0], 250);
  EXPECT_EQ(out->pixel(0, 0)[0], 0);
  // Too small is refused.
  EXPECT_FALSE(reduce_image(BgrView{halves.data(), 100, 80, 300}, *out));
}

}  // namespace
}  // namespace traverse::perception
