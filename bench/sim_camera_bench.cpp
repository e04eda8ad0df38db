// Render time of the simulator's stereo pair (sim/camera/stereo_renderer.hpp) at the three image
// sizes, on the open_field course from its start pose: best and mean of N pairs (one eye's left
// and right images). Run from a Release build: sim_camera_bench [pairs].
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "sim/camera/stereo_renderer.hpp"
#include "sim/course/course.hpp"
#include "sim/world/world_builder.hpp"

int main(int argc, char** argv) {
  using namespace traverse::sim;
  const int pairs = argc > 1 ? std::atoi(argv[1]) : 10;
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
    // Wall time and this thread's CPU time: on a shared, loaded machine the CPU time is the
    // renderer's own cost.
    double best = 1e9, total = 0.0, best_cpu = 1e9;
    for (int i = 0; i < pairs; ++i) {
      timespec c0{}, c1{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
      const auto t0 = std::chrono::steady_clock::now();
      renderer.render(pose, 0.0, static_cast<std::size_t>(i % 2));
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
      const double cpu_ms = static_cast<double>(c1.tv_sec - c0.tv_sec) * 1e3 +
                            static_cast<double>(c1.tv_nsec - c0.tv_nsec) * 1e-6;
      best = ms < best ? ms : best;
      best_cpu = cpu_ms < best_cpu ? cpu_ms : best_cpu;
      total += ms;
    }
    std::printf("%dx%d: wall best %.2f ms, mean %.2f ms; cpu best %.2f ms per pair (%d pairs)\n",
                s[0], s[1], best, total / pairs, best_cpu, pairs);
  }
  return 0;
}
