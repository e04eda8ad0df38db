#include "sim/camera/stereo_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/world/ray_cylinder.hpp"

namespace traverse::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinT = 1e-6;
constexpr double kStandingVegetationM = 0.1;  // above this, a ground hit is on the vegetation

struct Look {
  Rgb colour;
  double amplitude;  // texture contrast, relative brightness
  double scale_m;    // wavelength of the texture's first octave
};

// Object colours: bark, foliage, bush, rock, the orange plastic fence of paper figure 7.
constexpr Look kTrunkLook{{90, 65, 45}, 0.35, 0.12};
constexpr Look kCanopyLook{{40, 85, 30}, 0.45, 0.3};
constexpr Look kBushLook{{50, 100, 35}, 0.45, 0.2};
constexpr Look kRockLook{{125, 120, 112}, 0.35, 0.15};
constexpr Look kFenceLook{{240, 110, 20}, 0.4, 0.1};

Look look_of(PixelLabel label) {
  switch (label) {
    case PixelLabel::kTrunk:
      return kTrunkLook;
    case PixelLabel::kCanopy:
      return kCanopyLook;
    case PixelLabel::kBush:
      return kBushLook;
    case PixelLabel::kRock:
      return kRockLook;
    case PixelLabel::kFence:
      return kFenceLook;
    default: {
      const MaterialProperties& p = material_properties(static_cast<Material>(label));
      return {p.colour, p.texture_amplitude, p.texture_scale_m};
    }
  }
}

// Fractal value noise at a world point whose octaves fade out as their wavelength approaches the
// pixel's footprint (a cheap, continuous stand-in for a lens's averaging, so distant texture
// greys out instead of aliasing differently in the two cameras). In about [-1, 1].
double texture(const ValueNoise& noise, double u, double v, double scale, double footprint) {
  constexpr int kOctaves = 5;
  double sum = 0.0;
  double norm = 0.0;
  double amplitude = 1.0;
  double lambda = scale;
  for (int i = 0; i < kOctaves; ++i) {
    const double w = std::clamp(lambda / footprint * 0.5 - 1.0, 0.0, 1.0);
    if (w > 0.0) {
      const double offset = 17.31 * i;
      sum += amplitude * w * noise.at(u / lambda + offset, v / lambda - offset);
    }
    norm += amplitude;
    amplitude *= 0.65;
    lambda *= 0.5;
  }
  return 1.8 * sum / norm;
}

// Entry into a cylinder in front of the camera; `cap` tells whether through a flat end. A camera
// inside the cylinder draws nothing of it.
bool ray_enters_cylinder(const std::array<double, 3>& o, const std::array<double, 3>& d, double cx,
                         double cy, double r, double z0, double z1, double& t_hit, bool& cap) {
  CylinderSpan span;
  if (!ray_cylinder(o, d, cx, cy, r, z0, z1, span) || span.t_in < kMinT)
    return false;
  t_hit = span.t_in;
  cap = span.through_cap;
  return true;
}

}  // namespace

const char* to_string(PixelLabel label) {
  switch (label) {
    case PixelLabel::kTrunk:
      return "trunk";
    case PixelLabel::kCanopy:
      return "canopy";
    case PixelLabel::kBush:
      return "bush";
    case PixelLabel::kRock:
      return "rock";
    case PixelLabel::kFence:
      return "fence";
    case PixelLabel::kSky:
      return "sky";
    default:
      break;
  }
  const auto m = static_cast<std::size_t>(label);
  return m < kMaterialCount ? material_properties(static_cast<Material>(m)).name.data() : "?";
}

CameraPose camera_in_world(const VehiclePose& vehicle, const CameraPose& mount) {
  // Nose-up pitch is a negative rotation about the body's y (left) axis.
  const std::array<double, 9> rv = rotation_zyx(vehicle.yaw, -vehicle.pitch, vehicle.roll);
  CameraPose p;
  p.rotation = multiply(rv, mount.rotation);
  const std::array<double, 3>& m = mount.position;
  p.position = {vehicle.x + rv[0] * m[0] + rv[1] * m[1] + rv[2] * m[2],
                vehicle.y + rv[3] * m[0] + rv[4] * m[1] + rv[5] * m[2],
                vehicle.z + rv[6] * m[0] + rv[7] * m[1] + rv[8] * m[2]};
  return p;
}

bool StereoRenderer::open(const World& world, const CameraRig& rig, std::string& error) {
  world_ = nullptr;
  const GridGeometry& g = world.geometry();
  if (g.cols < 2 || g.rows < 2) {
    error = "stereo renderer: the world has no grid";
    return false;
  }
  if (rig.width() <= 0 || rig.height() <= 0 || rig.width() > 8192 || rig.height() > 8192) {
    error = "stereo renderer: invalid image size";
    return false;
  }
  rig_ = &rig;
  geometry_ = g;
  surface_.assign(g.cols * g.rows, 0.0f);
  surface_max_ = -kInf;
  for (std::size_t r = 0; r < g.rows; ++r) {
    for (std::size_t c = 0; c < g.cols; ++c) {
      const double x = g.x_min + g.cell * static_cast<double>(c);
      const double y = g.y_min + g.cell * static_cast<double>(r);
      const double s = world.height(x, y) + world.vegetation_height(x, y);
      surface_[g.index(c, r)] = static_cast<float>(s);
      surface_max_ = std::max(surface_max_, s);
    }
  }
  // Block b of a level spans nodes b*B .. b*B+B: the shared edge nodes bound the bilinear
  // surface inside it. Fine blocks are built from the nodes, coarse ones from the fine ones.
  for (std::size_t level = 0; level < kLevels; ++level) {
    BlockLevel& l = levels_[level];
    const auto block = static_cast<std::size_t>(kLevelCells[level]);
    l.size_m = g.cell * static_cast<double>(block);
    l.cols = (g.cols - 2) / block + 1;
    l.rows = (g.rows - 2) / block + 1;
    l.max.assign(l.cols * l.rows, -std::numeric_limits<float>::infinity());
    for (std::size_t br = 0; br < l.rows; ++br) {
      for (std::size_t bc = 0; bc < l.cols; ++bc) {
        float m = -std::numeric_limits<float>::infinity();
        for (std::size_t r = br * block; r <= std::min(br * block + block, g.rows - 1); ++r) {
          for (std::size_t c = bc * block; c <= std::min(bc * block + block, g.cols - 1); ++c)
            m = std::max(m, surface_[g.index(c, r)]);
        }
        l.max[br * l.cols + bc] = m;
      }
    }
  }
  // Object bases, so that rays need no height lookups per candidate.
  tree_base_.clear();
  bush_base_.clear();
  rock_base_.clear();
  for (const Tree& t : world.trees())
    tree_base_.push_back(world.height(t.x, t.y));
  for (const Bush& b : world.bushes())
    bush_base_.push_back(world.height(b.x, b.y));
  for (const Rock& r : world.rocks())
    rock_base_.push_back(world.height(r.x, r.y));
  const auto w = static_cast<std::size_t>(rig.width());
  const auto h = static_cast<std::size_t>(rig.height());
  rays_.assign(w * h * 2, 0.0f);
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      double xn = 0.0, yn = 0.0;
      rig.unproject(static_cast<double>(u), static_cast<double>(v), xn, yn);
      rays_[(v * w + u) * 2] = static_cast<float>(xn);
      rays_[(v * w + u) * 2 + 1] = static_cast<float>(yn);
    }
  }
  const drivers::camera::ImageFormat f{rig.width(), rig.height(),
                                       drivers::camera::PixelFormat::kBgr8};
  for (std::size_t i = 0; i < 2; ++i) {
    pixels_[i].assign(f.bytes(), 0);
    images_[i] = drivers::camera::Image{pixels_[i].data(), f.width, f.height, f.stride(),
                                        drivers::camera::PixelFormat::kBgr8};
    truth_[i].depth.assign(w * h, 0.0f);
    truth_[i].label.assign(w * h, PixelLabel::kSky);
  }
  world_ = &world;
  return true;
}

drivers::camera::ImageFormat StereoRenderer::format() const {
  if (rig_ == nullptr)
    return {};
  return {rig_->width(), rig_->height(), drivers::camera::PixelFormat::kBgr8};
}

double StereoRenderer::surface(double x, double y) const {
  const GridGeometry& g = geometry_;
  const double fx = std::clamp((x - g.x_min) / g.cell, 0.0, static_cast<double>(g.cols - 1));
  const double fy = std::clamp((y - g.y_min) / g.cell, 0.0, static_cast<double>(g.rows - 1));
  const auto c = std::min(static_cast<std::size_t>(fx), g.cols - 2);
  const auto r = std::min(static_cast<std::size_t>(fy), g.rows - 2);
  const double u = fx - static_cast<double>(c);
  const double v = fy - static_cast<double>(r);
  const float* p = surface_.data() + r * g.cols + c;
  const double bottom = p[0] + (p[1] - p[0]) * u;
  const double top = p[g.cols] + (p[g.cols + 1] - p[g.cols]) * u;
  return bottom + (top - bottom) * v;
}

Material StereoRenderer::ground_material(double x, double y) const {
  const World& w = *world_;
  if (surface(x, y) - w.height(x, y) < kStandingVegetationM)
    return w.material_at(x, y);
  // Standing vegetation: the bilinear surface rises towards the tallest corner of the cell, so
  // a hit on that slope belongs to the vegetation there, not to the nearest (bare) node.
  const GridGeometry& g = geometry_;
  const double fx = std::clamp((x - g.x_min) / g.cell, 0.0, static_cast<double>(g.cols - 1));
  const double fy = std::clamp((y - g.y_min) / g.cell, 0.0, static_cast<double>(g.rows - 1));
  const auto c = std::min(static_cast<std::size_t>(fx), g.cols - 2);
  const auto r = std::min(static_cast<std::size_t>(fy), g.rows - 2);
  std::size_t best_c = c, best_r = r;
  float best = -std::numeric_limits<float>::infinity();
  for (std::size_t j = 0; j < 2; ++j) {
    for (std::size_t i = 0; i < 2; ++i) {
      const float s = surface_[g.index(c + i, r + j)];
      if (s > best) {
        best = s;
        best_c = c + i;
        best_r = r + j;
      }
    }
  }
  return w.material_at(g.x_min + g.cell * static_cast<double>(best_c),
                       g.y_min + g.cell * static_cast<double>(best_r));
}

std::array<double, 3> StereoRenderer::surface_normal(double x, double y) const {
  const GridGeometry& g = geometry_;
  const double fx = std::clamp((x - g.x_min) / g.cell, 0.0, static_cast<double>(g.cols - 1));
  const double fy = std::clamp((y - g.y_min) / g.cell, 0.0, static_cast<double>(g.rows - 1));
  const auto c = std::min(static_cast<std::size_t>(fx), g.cols - 2);
  const auto r = std::min(static_cast<std::size_t>(fy), g.rows - 2);
  const double u = fx - static_cast<double>(c);
  const double v = fy - static_cast<double>(r);
  const float* p = surface_.data() + r * g.cols + c;
  const double gx = ((p[1] - p[0]) * (1.0 - v) + (p[g.cols + 1] - p[g.cols]) * v) / g.cell;
  const double gy = ((p[g.cols] - p[0]) * (1.0 - u) + (p[g.cols + 1] - p[1]) * u) / g.cell;
  const double n = std::sqrt(gx * gx + gy * gy + 1.0);
  return {-gx / n, -gy / n, 1.0 / n};
}

bool StereoRenderer::march_ground(const std::array<double, 3>& o, const std::array<double, 3>& d,
                                  double t_max, double& t_hit) const {
  const GridGeometry& g = geometry_;
  const double dxy = std::sqrt(d[0] * d[0] + d[1] * d[1]);
  const double dt = g.cell / std::max(dxy, 1e-9);  // one grid cell in the horizontal plane
  auto z_at = [&](double t) { return o[2] + d[2] * t; };
  auto above_at = [&](double t) { return z_at(t) - surface(o[0] + d[0] * t, o[1] + d[1] * t); };

  double t = 0.0;
  double above_prev = above_at(0.0);
  if (above_prev <= 0.0) {
    t_hit = kMinT;  // the lens is inside vegetation: it sees the grass right in front
    return true;
  }
  bool prev_valid = true;
  while (t < t_max) {
    const double x = o[0] + d[0] * t;
    const double y = o[1] + d[1] * t;
    if (x < g.x_min || y < g.y_min || x > g.x_max() || y > g.y_max())
      return false;  // off the world: the sky (or haze) beyond
    // Skip the largest block the ray passes wholly above (a ray is straight, so its lowest
    // point over a block is at the entry or the exit). Found from a point just past t, so a
    // ray standing on a block edge looks into the block ahead.
    const double xs = x + d[0] * dt * 1e-4;
    const double ys = y + d[1] * dt * 1e-4;
    bool skipped = false;
    for (const BlockLevel& l : levels_) {
      const double fx = std::max((xs - g.x_min) / l.size_m, 0.0);
      const double fy = std::max((ys - g.y_min) / l.size_m, 0.0);
      const auto bc = std::min(static_cast<std::size_t>(fx), l.cols - 1);
      const auto br = std::min(static_cast<std::size_t>(fy), l.rows - 1);
      const double x0 = g.x_min + l.size_m * static_cast<double>(bc);
      const double y0 = g.y_min + l.size_m * static_cast<double>(br);
      double t_exit = t_max;
      if (d[0] > 0.0)
        t_exit = std::min(t_exit, (x0 + l.size_m - o[0]) / d[0]);
      else if (d[0] < 0.0)
        t_exit = std::min(t_exit, (x0 - o[0]) / d[0]);
      if (d[1] > 0.0)
        t_exit = std::min(t_exit, (y0 + l.size_m - o[1]) / d[1]);
      else if (d[1] < 0.0)
        t_exit = std::min(t_exit, (y0 - o[1]) / d[1]);
      if (t_exit > t && std::min(z_at(t), z_at(t_exit)) > l.max[br * l.cols + bc]) {
        if (t_exit >= t_max)
          return false;
        t = t_exit;
        skipped = true;
        break;
      }
    }
    if (skipped) {
      prev_valid = false;  // above the block's highest node at its edge: still above ground
      continue;
    }
    if (!prev_valid) {
      above_prev = above_at(t);
      prev_valid = true;
      if (above_prev <= 0.0) {
        t_hit = t;
        return true;
      }
    }
    double t_next = std::min(t + dt, t_max);
    double above = above_at(t_next);
    if (above <= 0.0) {
      // Regula falsi inside the bracket: exact at once for a plane.
      double lo = t, a_lo = above_prev, hi = t_next, a_hi = above;
      double tm = hi;
      for (int k = 0; k < 6; ++k) {
        tm = lo + (hi - lo) * a_lo / (a_lo - a_hi);
        const double am = above_at(tm);
        if (std::abs(am) < 1e-7)
          break;
        if (am > 0.0) {
          lo = tm;
          a_lo = am;
        } else {
          hi = tm;
          a_hi = am;
        }
      }
      t_hit = tm;
      return true;
    }
    if (d[2] >= 0.0 && z_at(t_next) > surface_max_)
      return false;  // climbing above everything
    t = t_next;
    above_prev = above;
  }
  return false;
}

bool StereoRenderer::trace(const std::array<double, 3>& o, const std::array<double, 3>& d,
                           double t_max, Hit& hit) const {
  const World& w = *world_;
  // The ground first: the object walk then stops at the ground hit instead of max range.
  double best = t_max;
  bool found = false;
  double tg = 0.0;
  if (march_ground(o, d, t_max, tg)) {
    found = true;
    best = tg;
    hit.t = tg;
    const double px = o[0] + d[0] * tg;
    const double py = o[1] + d[1] * tg;
    hit.label = label_of(ground_material(px, py));
    hit.normal = surface_normal(px, py);
    hit.tex_u = px;
    hit.tex_v = py;
  }
  double t = 0.0;
  bool cap = false;
  auto take_cylinder = [&](PixelLabel label, double cx, double cy, double r, bool is_cap) {
    best = t;
    found = true;
    hit.t = t;
    hit.label = label;
    const double px = o[0] + d[0] * t;
    const double py = o[1] + d[1] * t;
    const double pz = o[2] + d[2] * t;
    if (is_cap) {
      hit.normal = {0.0, 0.0, d[2] < 0.0 ? 1.0 : -1.0};
      hit.tex_u = px;
      hit.tex_v = py;
    } else {
      const double ex = px - cx;
      const double ey = py - cy;
      const double n = std::max(std::sqrt(ex * ex + ey * ey), 1e-12);
      hit.normal = {ex / n, ey / n, 0.0};
      hit.tex_u = r * std::atan2(ey, ex);
      hit.tex_v = pz;
    }
  };
  w.object_index().for_ray(o[0], o[1], d[0], d[1], t_max, best, [&](const ObjectRef& ref) {
    const std::size_t i = ref.index;
    switch (ref.kind) {
      case ObjectKind::kTree: {
        const Tree& tr = w.trees()[i];
        const double base = tree_base_[i];
        if (ray_enters_cylinder(o, d, tr.x, tr.y, tr.trunk_radius, base - 0.5, base + tr.height, t,
                                cap) &&
            t < best) {
          take_cylinder(PixelLabel::kTrunk, tr.x, tr.y, tr.trunk_radius, cap);
        }
        if (ray_enters_cylinder(o, d, tr.x, tr.y, tr.canopy_radius, base + tr.canopy_base,
                                base + tr.height, t, cap) &&
            t < best) {
          take_cylinder(PixelLabel::kCanopy, tr.x, tr.y, tr.canopy_radius, cap);
        }
        break;
      }
      case ObjectKind::kBush: {
        const Bush& b = w.bushes()[i];
        const double base = bush_base_[i];
        if (ray_enters_cylinder(o, d, b.x, b.y, b.radius, base - 0.5, base + b.height, t, cap) &&
            t < best) {
          take_cylinder(PixelLabel::kBush, b.x, b.y, b.radius, cap);
        }
        break;
      }
      case ObjectKind::kRock: {
        const Rock& r = w.rocks()[i];
        const double base = rock_base_[i];
        if (ray_enters_cylinder(o, d, r.x, r.y, r.radius, base - 0.5, base + r.height, t, cap) &&
            t < best) {
          take_cylinder(PixelLabel::kRock, r.x, r.y, r.radius, cap);
        }
        break;
      }
      case ObjectKind::kFence: {
        // Thin: the vertical plane through the centre line, as World::ray_cast has it.
        const FenceSegment& f = w.fences()[i];
        const double ex = f.x1 - f.x0;
        const double ey = f.y1 - f.y0;
        const double denom = d[0] * ey - d[1] * ex;
        if (std::abs(denom) < 1e-12)
          break;
        const double wx = f.x0 - o[0];
        const double wy = f.y0 - o[1];
        const double tf = (wx * ey - wy * ex) / denom;
        const double s = (wx * d[1] - wy * d[0]) / denom;
        if (tf < kMinT || tf >= best || s < 0.0 || s > 1.0)
          break;
        const double px = o[0] + d[0] * tf;
        const double py = o[1] + d[1] * tf;
        const double z = o[2] + d[2] * tf;
        const double ground = w.height(px, py);
        if (z < ground - 0.5 || z > ground + f.height)
          break;
        best = tf;
        found = true;
        hit.t = tf;
        hit.label = PixelLabel::kFence;
        const double len = std::max(std::sqrt(ex * ex + ey * ey), 1e-12);
        double nx = ey / len;
        double ny = -ex / len;
        if (nx * d[0] + ny * d[1] > 0.0) {
          nx = -nx;
          ny = -ny;
        }
        hit.normal = {nx, ny, 0.0};
        hit.tex_u = s * len;
        hit.tex_v = z - ground;
        break;
      }
      case ObjectKind::kNone:
        break;
    }
  });
  return found;
}

void StereoRenderer::render_camera(const VehiclePose& pose, double t_s, std::size_t eye,
                                   std::size_t side, drivers::camera::Image& out,
                                   CameraTruth* truth) const {
  const CameraRig& rig = *rig_;
  const World& w = *world_;
  const CameraPose cam = camera_in_world(pose, rig.mount(eye, side));
  const std::array<double, 9>& m = cam.rotation;
  const SkyLighting& sky = w.sky();
  const std::array<double, 3> sun = sky.sun_direction();
  const double direct = sky.sun_intensity * sky.illumination(t_s);
  const double f = rig.focal_px();
  const double max_range = rig.config().max_range_m;
  const int width = rig.width();
  const int height = rig.height();
  const ValueNoise& noise = w.texture_noise();
  for (int v = 0; v < height; ++v) {
    std::uint8_t* row = out.row(v);
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(u);
      const double xn = rays_[i * 2];
      const double yn = rays_[i * 2 + 1];
      // Body-frame direction (forward 1, left -xn, up -yn): the hit parameter is the depth.
      const std::array<double, 3> d = {m[0] - m[1] * xn - m[2] * yn, m[3] - m[4] * xn - m[5] * yn,
                                       m[6] - m[7] * xn - m[8] * yn};
      const double len = std::sqrt(1.0 + xn * xn + yn * yn);
      Hit hit;
      double r = 0.0, g = 0.0, b = 0.0;
      if (trace(cam.position, d, max_range / len, hit)) {
        const Look look = look_of(hit.label);
        const double cos_view =
            std::abs(hit.normal[0] * d[0] + hit.normal[1] * d[1] + hit.normal[2] * d[2]) / len;
        const double footprint = hit.t * len / f / std::max(cos_view, 0.25);
        const double tex = texture(noise, hit.tex_u, hit.tex_v, look.scale_m, footprint);
        const double lambert =
            std::max(0.0, hit.normal[0] * sun[0] + hit.normal[1] * sun[1] + hit.normal[2] * sun[2]);
        const double k = (1.0 + look.amplitude * tex) * (sky.ambient + direct * lambert);
        r = look.colour.r * k;
        g = look.colour.g * k;
        b = look.colour.b * k;
        if (truth != nullptr) {
          truth->depth[i] = static_cast<float>(hit.t);
          truth->label[i] = hit.label;
        }
      } else {
        // Lighter towards the horizon; untextured, so stereo finds nothing to match there.
        const double elevation = d[2] / len;
        const double haze = 0.35 * (1.0 - std::clamp(elevation * 4.0, 0.0, 1.0));
        r = sky.sky_colour.r + (255.0 - sky.sky_colour.r) * haze;
        g = sky.sky_colour.g + (255.0 - sky.sky_colour.g) * haze;
        b = sky.sky_colour.b + (255.0 - sky.sky_colour.b) * haze;
        if (truth != nullptr) {
          truth->depth[i] = 0.0f;
          truth->label[i] = PixelLabel::kSky;
        }
      }
      std::uint8_t* p = row + static_cast<std::ptrdiff_t>(u) * 3;
      p[0] = static_cast<std::uint8_t>(std::clamp(b + 0.5, 0.0, 255.0));
      p[1] = static_cast<std::uint8_t>(std::clamp(g + 0.5, 0.0, 255.0));
      p[2] = static_cast<std::uint8_t>(std::clamp(r + 0.5, 0.0, 255.0));
    }
  }
}

bool StereoRenderer::render_into(const VehiclePose& pose, double t_s, std::size_t eye,
                                 drivers::camera::Image& left, drivers::camera::Image& right,
                                 CameraTruth* left_truth, CameraTruth* right_truth) const {
  if (!ready() || eye >= kEyeCount)
    return false;
  const drivers::camera::ImageFormat f = format();
  if (!left.matches(f) || !right.matches(f))
    return false;
  render_camera(pose, t_s, eye, kLeftCamera, left, left_truth);
  render_camera(pose, t_s, eye, kRightCamera, right, right_truth);
  return true;
}

bool StereoRenderer::render(const VehiclePose& pose, double t_s, std::size_t eye) {
  return render_into(pose, t_s, eye, images_[0], images_[1], &truth_[0], &truth_[1]);
}

}  // namespace traverse::sim
