#include "firmware_like/record/message_schema.hpp"

#include <array>
#include <cstring>

#include "firmware_like/msg/catalog.hpp"
#include "firmware_like/msg/kernel_message_fields.hpp"
#include "firmware_like/msg/schema_text.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"

namespace traverse::record {
namespace {

template <class T>
constexpr RecordedType describe() {
  static_assert(msg::Described<T>, "every recorded type needs its MessageFields");
  return RecordedType{T::kTypeId, T::kTypeName, static_cast<std::uint32_t>(sizeof(T)),
                      msg::fields<T>()};
}

template <class... Catalog>
constexpr auto table(msg::TypeList<Catalog...>) {
  return std::array<RecordedType, 3 + sizeof...(Catalog)>{
      describe<rcs::NodeCommand>(), describe<rcs::NodeStatus>(), describe<rcs::HierarchyStatus>(),
      describe<Catalog>()...};
}

constexpr auto kTypes = table(msg::CatalogTypes{});

}  // namespace

const RecordedType* find_recorded_type(std::uint16_t id) {
  for (const RecordedType& t : kTypes) {
    if (t.id == id)
      return &t;
  }
  return nullptr;
}

std::span<const RecordedType> recorded_types() {
  return kTypes;
}

std::string schema_text(const RecordedType& type) {
  return msg::compact_schema(type.type_name, type.fields, type.size);
}

std::size_t encoded_size(std::span<const std::byte> message) {
  std::size_t n = message.size();
  // A word at a time while the tail is zero, then byte by byte.
  constexpr std::size_t kWord = sizeof(std::uint64_t);
  while (n >= kWord) {
    std::uint64_t w;
    std::memcpy(&w, message.data() + n - kWord, kWord);
    if (w != 0)
      break;
    n -= kWord;
  }
  while (n > 0 && message[n - 1] == std::byte{0})
    --n;
  return n;
}

}  // namespace traverse::record
