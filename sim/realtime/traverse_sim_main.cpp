// `traverse-sim`: the simulator as its own real-time process (docs/simulator.md).
#include <iostream>

#include "sim/realtime/realtime_sim.hpp"

int main(int argc, char** argv) {
  return traverse::sim::realtime_sim_main(argc, argv, std::cout, std::cerr);
}
