// Render time of the simulator's stereo pair (sim/camera/stereo_renderer.hpp) at the three image
// sizes, on the open_field course from its start pose: the fast path (pyramid march, per-tile
// object lists) against the reference path measured in the same process, pairs interleaved, so
// the ratio holds on a shared, loaded machine. Also how far the two paths' truth differs.
// Run from a Release build: sim_camera_bench [pairs].
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "sim/camera/stereo_renderer.hpp"
#include "sim/course/course.hpp"
#include "sim/world/world_builder.hpp"

namespace {

double thread_cpu_ms() {
  timespec c{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c);
  return static_cast<double>(c.tv_sec) * 1e3 + static_cast<double>(c.tv_nsec) * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace traverse::sim;
  const int pairs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  Course course;
  traverse::rcs::ConfigError error;
  const char* file = TRAVERSE_SOURCE_DIR "/config/courses/open_field.toml";
  if (!load_course(file, course, error)) {
    std::fprintf(stderr, "%s\n", error.to_string().c_str());
    return 1;
  }
  auto world = std::make_unique<World>();
  build_world(course.world, *world);
  const VehiclePose pose{course.start_x,
                         course.start_y,
                         world->height(course.start_x, course.start_y),
                         course.start_yaw_rad,
                         0.0,
                         0.0};
  const int sizes[3][2] = {{128, 96}, {256, 192}, {512, 384}};
  std::printf("CPU time of this thread per stereo pair (one eye), best of %d\n", pairs);
  for (const auto& s : sizes) {
    CameraRigConfig c = default_camera_rig();
    c.width = s[0];
    c.height = s[1];
    const CameraRig rig(c);
    StereoRenderer renderer;
    std::string why;
    if (!renderer.open(*world, rig, why)) {
      std::fprintf(stderr, "%s\n", why.c_str());
      return 1;
    }
    // Truth of both paths for eye 0, compared pixel by pixel.
    renderer.set_path(StereoRenderer::Path::kReference);
    renderer.render(pose, 0.0, 0);
    const CameraTruth reference = renderer.truth(kLeftCamera);
    renderer.set_path(StereoRenderer::Path::kFast);
    renderer.render(pose, 0.0, 0);
    const CameraTruth& fast = renderer.truth(kLeftCamera);
    std::size_t label_diff = 0, depth_diff = 0;
    for (std::size_t i = 0; i < fast.depth.size(); ++i) {
      label_diff += fast.label[i] != reference.label[i];
      const double a = fast.depth[i], b = reference.depth[i];
      depth_diff += std::abs(a - b) > 1e-3 * std::max(a, b) + 1e-6;
    }
    double best[2] = {1e9, 1e9};
    for (int i = 0; i < pairs; ++i) {
      for (int p = 0; p < 2; ++p) {
        renderer.set_path(p == 0 ? StereoRenderer::Path::kReference : StereoRenderer::Path::kFast);
        const double t0 = thread_cpu_ms();
        renderer.render(pose, 0.0, static_cast<std::size_t>(i % 2));
        best[p] = std::min(best[p], thread_cpu_ms() - t0);
      }
    }
    const double per_camera = best[1] / 2.0;
    std::printf(
        "%dx%d: reference %.2f ms, fast %.2f ms per pair (%.2f ms, %.1f fps per camera), "
        "speed-up %.2fx; truth differs at %zu labels, %zu depths (>0.1%%) of %zu pixels\n",
        s[0], s[1], best[0], best[1], per_camera, 1000.0 / per_camera, best[0] / best[1],
        label_diff, depth_diff, fast.depth.size());
  }
  return 0;
}
