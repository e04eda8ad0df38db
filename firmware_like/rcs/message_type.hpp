// What the kernel knows of a message type: its name (as written in config files), its numeric id
// (on the wire and in channel headers) and its size. Messages are fixed-size, trivially copyable
// structs; the catalog of real types lives in firmware_like/msg (DESIGN.md section 4).
#pragma once

#include <array>
#include <concepts>
#include <cstdint>
#include <type_traits>

namespace traverse::rcs {

struct MessageTypeInfo {
  const char* name;
  std::uint16_t id;
  std::uint32_t size;
};

// A message type carries its id and name as constants, and copies as plain bytes.
template <class T>
concept Message = std::is_trivially_copyable_v<T> && requires {
  { T::kTypeId } -> std::convertible_to<std::uint16_t>;
  { T::kTypeName } -> std::convertible_to<const char*>;
};

template <Message T>
constexpr MessageTypeInfo type_info_of() {
  return MessageTypeInfo{T::kTypeName, T::kTypeId, static_cast<std::uint32_t>(sizeof(T))};
}

// Type ids 1..99 belong to the kernel (firmware_like/rcs); the message catalog starts at 100.
constexpr std::uint16_t kFirstCatalogTypeId = 100;

// The name/id/size table for a list of message types, built at compile time.
template <Message... T>
constexpr std::array<MessageTypeInfo, sizeof...(T)> type_table() {
  return {type_info_of<T>()...};
}

}  // namespace traverse::rcs
