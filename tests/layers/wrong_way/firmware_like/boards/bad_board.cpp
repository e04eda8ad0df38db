// A board that switches on the simulator: check_layers must refuse it.
#if TRAVERSE_SIM
#include "sim/rig/sim_rig.hpp"
#endif
