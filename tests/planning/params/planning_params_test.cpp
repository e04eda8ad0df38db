// Each planning config struct's descriptor rows against config/<file>.toml and docs/config.md:
// the shipped file loads and writes every parameter (an unknown key fails the load), and the
// docs block for the struct is exactly the table the rows render (defaults and shipped values).
// A parameter missing from the file or the docs, or a changed default, fails here.
#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "planning/behaviours/behaviours_config.hpp"
#include "planning/comms/comms_config.hpp"
#include "planning/cost_table/planner_config.hpp"
#include "planning/follower/follower_config.hpp"
#include "planning/mission/supervisor_config.hpp"

#include "tests/support/shipped_params.hpp"

namespace traverse::planning {
namespace {

struct Case {
  const char* stem;
  std::string (*problems)();
};

const Case kCases[] = {
    {"follower",
     [] { return test::shipped_file_problems(follower::follower_params(), "follower"); }},
    {"behaviours",
     [] { return test::shipped_file_problems(behaviours::behaviours_params(), "behaviours"); }},
    {"comms", [] { return test::shipped_file_problems(comms::comms_params(), "comms"); }},
    {"planner",
     [] { return test::shipped_file_problems(cost_table::planner_params(), "planner"); }},
    {"supervisor",
     [] { return test::shipped_file_problems(supervisor::supervisor_params(), "supervisor"); }},
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.stem;
}

class PlanningParams : public ::testing::TestWithParam<Case> {};

TEST_P(PlanningParams, ShippedFileAndDocsMatchTheRows) {
  const std::string found = GetParam().problems();
  EXPECT_TRUE(found.empty()) << found;
}

INSTANTIATE_TEST_SUITE_P(ConfigFiles, PlanningParams, ::testing::ValuesIn(kCases),
                         [](const auto& test) { return std::string(test.param.stem); });

}  // namespace
}  // namespace traverse::planning
