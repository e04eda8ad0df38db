// Writes one a priori colour model file (paper section 3.1.2: models for mulch and white lime
// paths and orange fences) from synthetic samples around a mean colour. Offline tool; the files
// in config/color_models/ were made with it (docs/color-model.md).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "perception/colour_model/model_set.hpp"

int main(int argc, char** argv) {
  using namespace traverse::perception;
  if (argc != 10) {
    std::fprintf(stderr,
                 "usage: %s NAME ground|obstacle B G R SPREAD SAMPLES SEED OUTPUT\n"
                 "  e.g. %s mulch ground 40 60 90 10 20000 1 config/color_models/mulch.trvs\n",
                 argv[0], argv[0]);
    return 2;
  }
  const std::string cls = argv[2];
  if (cls != "ground" && cls != "obstacle") {
    std::fprintf(stderr, "class must be ground or obstacle, not '%s'\n", cls.c_str());
    return 2;
  }
  const PriorModel model = make_synthetic_prior(
      argv[1], cls == "ground" ? ModelClass::kGround : ModelClass::kObstacle, std::atoi(argv[3]),
      std::atoi(argv[4]), std::atoi(argv[5]), std::atoi(argv[6]),
      static_cast<std::uint32_t>(std::strtoul(argv[7], nullptr, 10)),
      std::strtoull(argv[8], nullptr, 10));
  const auto result = save_prior_model(argv[9], model);
  if (!result.ok()) {
    std::fprintf(stderr, "%s\n", result.what());
    return 1;
  }
  std::printf("wrote %s (%s, %u samples)\n", argv[9], cls.c_str(), model.samples);
  return 0;
}
