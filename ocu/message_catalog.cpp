#include "ocu/message_catalog.hpp"

#include <array>

#include "firmware_like/msg/catalog.hpp"
#include "firmware_like/msg/kernel_message_fields.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"
#include "firmware_like/record/replay_control.hpp"

namespace traverse::ocu {
namespace {

template <class T>
constexpr DescribedType describe() {
  static_assert(msg::Described<T>, "every channel type needs its MessageFields to be shown");
  return DescribedType{T::kTypeId, T::kTypeName, static_cast<std::uint32_t>(sizeof(T)),
                       msg::described_name<T>(), msg::fields<T>()};
}

template <class... Catalog>
constexpr auto table(msg::TypeList<Catalog...>) {
  // The replay's own state (firmware_like/record/replay_control.hpp) last: a stepped replay
  // shares it beside the controller's channels.
  return std::array<DescribedType, 4 + sizeof...(Catalog)>{
      describe<rcs::NodeCommand>(), describe<rcs::NodeStatus>(), describe<rcs::HierarchyStatus>(),
      describe<Catalog>()..., describe<record::ReplayState>()};
}

constexpr auto kTypes = table(msg::CatalogTypes{});

}  // namespace

std::span<const DescribedType> described_types() {
  return kTypes;
}

const DescribedType* find_described_type(std::uint16_t id) {
  for (const DescribedType& t : kTypes) {
    if (t.id == id)
      return &t;
  }
  return nullptr;
}

}  // namespace traverse::ocu
