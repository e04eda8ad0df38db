// Generated course families (issue 30, item 1; docs/courses.md "Generated families"): a plain
// function from (family, seed) to an ordinary course file, so a controller can be judged on
// courses nobody tuned it on (paper section 7: LAGR's tests were run on courses the teams had
// never seen). Each family stresses one thing the paper's LAGR tests stress (a cul-de-sac, a
// path to learn, tall grass, a forest, fences, a ditch, slopes and mud, dusk without stereo);
// `mixed` draws one of them per seed. The draws come from the generator's own PRNG (splitmix64
// seeding xoshiro256**), never from std:: distributions, so a (family, seed) gives the same file
// with every standard library. This layer does not check the floor (it is sim/runner's):
// runner::generate_course_with_floor redraws until the course has one. Host start-up code.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "sim/course/course.hpp"

namespace traverse::sim {

enum class CourseFamily : std::uint8_t {
  kPocket,
  kPath,
  kGrass,
  kForest,
  kFence,
  kDitch,
  kSlope,
  kDusk,
  kMixed,
  kCount,
};

// "pocket", "path", ... in enum order.
std::span<const std::string_view> course_family_names();
bool course_family_of(std::string_view name, CourseFamily& out);
std::string_view course_family_name(CourseFamily family);

struct Range {
  double min;
  double max;
};

// The ranges every generated course is drawn from, uniformly unless a comment says otherwise.
// Lengths in metres, angles in degrees, "u" a fraction of the start-goal distance along the
// line. docs/courses.md lists them; changing any of them changes the courses of every seed and
// so resets the held-out evaluation table (issue 30: tune on seeds 0-999, report on 10000-10049).
namespace generated {
// Every family.
inline constexpr Range kGoalDistance_m{80.0, 150.0};
inline constexpr Range kGoalBearing_deg{-180.0, 180.0};   // counter-clockwise from east
inline constexpr Range kStartYawOffset_deg{-30.0, 30.0};  // start yaw minus the goal's bearing
inline constexpr double kGoalRadius_m = 2.0;
inline constexpr double kDefaultTimeLimit_s = 240.0;  // until set_time_limit()
inline constexpr double kWorldMargin_m = 25.0;  // world edge past start, goal and every feature
inline constexpr Range kRoughness_m{0.02, 0.04};
inline constexpr Range kHillAmplitude_m{0.1, 0.4};
inline constexpr Range kSunAzimuth_deg{0.0, 360.0};
inline constexpr Range kSunElevation_deg{30.0, 70.0};
inline constexpr Range kBackgroundTrees{5.0, 25.0};  // over the world (not path, dusk)
// pocket: a cul-de-sac of touching hedges, U, V or arc (one in three each), closed end on the
// line, open toward the start, its axis turned off the line by up to kPocketAxis_deg but never
// past kPocketMouthFraction of the turn at which the straight line would miss the mouth.
inline constexpr Range kPocketClosedEnd_u{0.45, 0.65};
inline constexpr Range kPocketDepth_m{12.0, 30.0};
inline constexpr Range kPocketWidth_m{14.0, 36.0};
inline constexpr Range kPocketAxis_deg{-40.0, 40.0};
inline constexpr double kPocketMouthFraction = 0.6;
inline constexpr Range kPocketHedgeRadius_m{0.8, 1.0};
inline constexpr Range kPocketHedgeHeight_m{1.8, 2.5};
// path: a path from start to goal in legs with sideways detours, dead ends (spurs straight on
// past a turn or toward the goal) ending in cover; cover over the whole world is dense bushes,
// tall grass with bushes, or trees (one in three each).
inline constexpr Range kPathLegs{3.0, 5.0};  // integer
inline constexpr Range kPathDetour_m{8.0, 25.0};
inline constexpr Range kRoadWidth_m{3.0, 4.0};      // dirt_road (one in three)
inline constexpr Range kFootpathWidth_m{1.5, 2.5};  // lime_path or mulch_path
inline constexpr Range kPathDeadEnds{1.0, 3.0};     // integer
inline constexpr Range kDeadEndLength_m{10.0, 30.0};
inline constexpr Range kBrushDensity_per_m2{0.10, 0.20};  // bushes (half as many over grass)
inline constexpr Range kPathTreeDensity_per_m2{0.04, 0.08};
// grass: a stadium-shaped band of tall grass across the line, plus procedural patches.
inline constexpr Range kBandCentre_u{0.35, 0.65};
inline constexpr Range kGrassBandDepth_m{15.0, 50.0};    // along the line
inline constexpr Range kGrassBandLength_m{40.0, 120.0};  // across it
inline constexpr Range kBandAngle_deg{-45.0, 45.0};      // the band's turn off square to the line
inline constexpr Range kGrassPatchFraction{0.0, 0.1};
// forest: a band of explicit trees with low canopies, bushes and rocks across the line.
inline constexpr Range kForestBandDepth_m{20.0, 50.0};
inline constexpr Range kForestBandLength_m{60.0, 120.0};
inline constexpr Range kForestTreeDensity_per_m2{0.008, 0.02};
inline constexpr Range kForestTrunkRadius_m{0.12, 0.35};
inline constexpr Range kForestCanopyRadius_m{1.5, 4.0};
inline constexpr Range kForestCanopyBase_m{0.8, 2.5};
inline constexpr Range kForestTreeHeight_m{4.0, 10.0};
inline constexpr Range kForestBushDensity_per_m2{0.003, 0.01};
inline constexpr Range kForestBushRadius_m{0.5, 1.2};
inline constexpr Range kForestBushHeight_m{0.8, 1.8};
inline constexpr Range kForestRockDensity_per_m2{0.002, 0.008};
inline constexpr Range kForestRockRadius_m{0.2, 0.5};
inline constexpr Range kForestRockHeight_m{0.2, 0.5};
// fence and ditch: 1 or 2 barriers centred on the line between these u, each with one gap.
inline constexpr Range kBarrierCount{1.0, 2.0};         // integer
inline constexpr Range kBarrier_u{0.3, 0.75};           // split evenly among the barriers
inline constexpr Range kBarrierGapOffset_m{5.0, 30.0};  // gap centre from the line, either side
inline constexpr Range kFenceLength_m{50.0, 110.0};
inline constexpr Range kFenceAngle_deg{-45.0, 45.0};
inline constexpr Range kFenceHeight_m{0.8, 1.2};
inline constexpr Range kFenceGap_m{2.5, 4.0};
inline constexpr Range kDitchLength_m{60.0, 120.0};
inline constexpr Range kDitchAngle_deg{-60.0, 60.0};
inline constexpr Range kDitchWidth_m{1.5, 3.0};
inline constexpr Range kDitchDepth_m{0.6, 1.2};   // banks steeper than the lethal slope
inline constexpr Range kDitchBridge_m{3.0, 5.0};  // undisturbed ground between the two halves
// slope: a tilted world with rolling hills, hills near the line and strips of mud.
inline constexpr Range kTilt{0.03, 0.12};  // rise per metre, in a direction drawn 0..360
inline constexpr Range kSlopeHillAmplitude_m{0.5, 1.5};
inline constexpr Range kSlopeHillScale_m{25.0, 50.0};
inline constexpr Range kSlopeHills{2.0, 5.0};  // integer
inline constexpr Range kSlopeHillRadius_m{8.0, 20.0};
inline constexpr Range kSlopeHillHeight_m{1.0, 4.0};
inline constexpr Range kMudStrips{1.0, 3.0};  // integer
inline constexpr Range kMudWidth_m{4.0, 12.0};
inline constexpr Range kMudLength_m{10.0, 40.0};
inline constexpr Range kFeature_u{0.2, 0.8};  // where slope's hills and mud lie along the line
inline constexpr Range kFeatureSide_m{-20.0, 20.0};  // and beside it
// dusk: stereo off, the sun low and dim, an open field of trees and bushes with a hill.
inline constexpr Range kDuskSunElevation_deg{2.0, 10.0};
inline constexpr Range kDuskAmbient{0.08, 0.2};
inline constexpr Range kDuskSunIntensity{0.1, 0.3};
inline constexpr Range kDuskTrees{20.0, 50.0};
inline constexpr Range kDuskBushes{20.0, 40.0};
inline constexpr Range kDuskHillRadius_m{8.0, 15.0};
inline constexpr Range kDuskHillHeight_m{0.8, 1.8};
inline constexpr Range kDuskPatchFraction{0.0, 0.08};
}  // namespace generated

struct GeneratedCourse {
  CourseFamily family = CourseFamily::kPocket;  // as asked
  CourseFamily drawn = CourseFamily::kPocket;   // whose features it has (mixed: the one drawn)
  std::uint64_t seed = 0;
  int attempt = 0;
  double goal_distance_m = 0.0;
  double goal_bearing_deg = 0.0;  // from the start, counter-clockwise from east (as yaw_deg)
  std::string text;               // the course file
  Course course;                  // `text` as the loader reads it
};

// Draw `attempt` (0, 1, ...) of the course of `family` for `seed`: every attempt is a fresh
// deterministic draw, for redrawing a course without a floor. The time limit is
// generated::kDefaultTimeLimit_s until set_time_limit() replaces it. False only when the text
// does not load (a generator defect), with the loader's message.
bool generate_course(CourseFamily family, std::uint64_t seed, int attempt, GeneratedCourse& out,
                     std::string& error);
// Sets the course's time limit and rewrites its text to match.
void set_time_limit(GeneratedCourse& generated, double time_limit_s);

// A course written as a course file that load_course() reads back to the same Course (numbers in
// their shortest exact form; every key written). Used for generated courses and for a shipped
// course run with another world seed.
std::string course_toml(const Course& course);

}  // namespace traverse::sim
