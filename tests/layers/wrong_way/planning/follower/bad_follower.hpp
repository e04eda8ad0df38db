// An algorithm library that binds to a channel: check_layers must refuse it.
#pragma once
#include "firmware_like/rcs/channel.hpp"
