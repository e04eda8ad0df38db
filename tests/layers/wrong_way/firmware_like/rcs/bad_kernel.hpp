// A kernel header that reaches into the simulator: check_layers must refuse it.
#pragma once
#include "sim/world/world.hpp"
