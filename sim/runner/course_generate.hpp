// `traverse course generate` (issue 30, item 1; docs/courses.md "Generated families"): a course of
// a generated family, checked for a floor before it is written. The generator (sim/course) draws
// the course; here, above it, the world is built and the course floor (course_floor.hpp) found,
// redrawing up to kGenerateAttempts times when the draw left no clear way to the goal, and the
// time limit set from the floor. Host start-up code.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

#include "sim/course/course_generator.hpp"
#include "sim/runner/course_floor.hpp"
#include "sim/vehicle/vehicle_params.hpp"

namespace traverse::runner {

// Draws tried per (family, seed) before giving up; each is deterministic, so is the result.
inline constexpr int kGenerateAttempts = 8;
// The time limit: this many times the floor's time, rounded up to 10 s, and never below the
// minimum (a LAGR run had a few minutes).
inline constexpr double kTimeLimitPerFloorTime = 3.0;
inline constexpr double kMinTimeLimit_s = 180.0;

struct CheckedCourse {
  sim::GeneratedCourse generated;  // its time limit set from the floor
  CourseFloor floor;
};

// The first of the draws 0 .. kGenerateAttempts - 1 with a floor for a vehicle of `vehicle`'s
// body radius and top speed; false with the reason when none has one.
bool generate_course_with_floor(sim::CourseFamily family, std::uint64_t seed,
                                const sim::VehicleParams& vehicle, CheckedCourse& out,
                                std::string& error);

// --family NAME as the commands take it: false, with "error: --family NAME: unknown family (one
// of ...)" on `err`, for a name that is none.
bool family_option(const std::string& name, sim::CourseFamily& family, std::ostream& err);

struct CourseGenerateOptions {
  std::string family;
  std::uint64_t seed = 0;
  std::string out;                // the course file to write
  std::string config = "config";  // for the vehicle's size and top speed (comms.toml)
};

// 0 when the file is written (one line: file, family, seed, goal, floor), 1 on an error.
int run_course_generate_command(const CourseGenerateOptions& options, std::ostream& out,
                                std::ostream& err);

}  // namespace traverse::runner
