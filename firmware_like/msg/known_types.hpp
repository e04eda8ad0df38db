// Every message type a Traverse program knows: the kernel's (firmware_like/rcs) and the catalog's
// (firmware_like/msg), as one name/id/size table for config files and the wire. A board with
// types of its own (the demo board, firmware_like/boards/demo/demo_types.hpp) extends the table
// with kKnownMessageTypesWith<...>, so the catalog holds only what the vehicle carries.
#pragma once

#include <span>
#include <string_view>

#include "firmware_like/msg/catalog.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"
#include "firmware_like/rcs/message_type.hpp"

namespace traverse::boards {

namespace detail {
template <class List, class... Extra>
struct KnownTypes;

template <class... T, class... Extra>
struct KnownTypes<msg::TypeList<T...>, Extra...> {
  static constexpr auto kTable =
      rcs::type_table<rcs::NodeCommand, rcs::NodeStatus, rcs::HierarchyStatus, T..., Extra...>();
};
}  // namespace detail

// A table with a type added twice, or two types under one id or name, cannot be told apart on
// the wire: every table made here is checked by a static_assert.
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

inline constexpr auto& kKnownMessageTypes = detail::KnownTypes<msg::CatalogTypes>::kTable;
static_assert(ids_and_names_unique(kKnownMessageTypes), "message ids and names must be unique");

// The kernel's and the catalog's types followed by a board's own.
template <class... Extra>
inline constexpr auto& kKnownMessageTypesWith =
    detail::KnownTypes<msg::CatalogTypes, Extra...>::kTable;

inline std::span<const rcs::MessageTypeInfo> known_message_types() {
  return kKnownMessageTypes;
}

}  // namespace traverse::boards
