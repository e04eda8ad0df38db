// Every message type a Traverse program knows: the kernel's (firmware_like/rcs) and the catalog's
// (firmware_like/msg), as one name/id/size table for config files and the wire.
#pragma once

#include <span>
#include <string_view>

#include "firmware_like/msg/catalog.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"
#include "firmware_like/rcs/message_type.hpp"

namespace traverse::boards {

namespace detail {
template <class List>
struct KnownTypes;

template <class... T>
struct KnownTypes<msg::TypeList<T...>> {
  static constexpr auto kTable =
      rcs::type_table<rcs::NodeCommand, rcs::NodeStatus, rcs::HierarchyStatus, T...>();
};

constexpr bool ids_and_names_unique(std::span<const rcs::MessageTypeInfo> table) {
  for (std::size_t i = 0; i < table.size(); ++i) {
    for (std::size_t j = i + 1; j < table.size(); ++j) {
      if (table[i].id == table[j].id)
        return false;
      if (std::string_view(table[i].name) == std::string_view(table[j].name))
        return false;
    }
  }
  return true;
}
}  // namespace detail

inline constexpr auto& kKnownMessageTypes = detail::KnownTypes<msg::CatalogTypes>::kTable;
static_assert(detail::ids_and_names_unique(kKnownMessageTypes),
              "message ids and names must be unique");

inline std::span<const rcs::MessageTypeInfo> known_message_types() {
  return kKnownMessageTypes;
}

}  // namespace traverse::boards
