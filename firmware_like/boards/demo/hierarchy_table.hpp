// The hierarchy as a text table: each node's state, health, command serials, heartbeat, timing
// and fault counts (the text form of the paper's hierarchy view, section 6, figure 15).
#pragma once

#include <iosfwd>

#include "firmware_like/rcs/kernel_messages.hpp"

namespace traverse::boards {

void print_hierarchy_table(const rcs::HierarchyStatus& hierarchy, std::ostream& out);

}  // namespace traverse::boards
