// Every message type the operator station can show, by type id, with its field table
// (firmware_like/msg/field_info.hpp): the kernel's (command, status, hierarchy) and the whole
// catalog's, so a channel of any placement is decoded field by field and advertised with the
// JSON Schema of the same table (DESIGN.md section 9; paper section 6: "read any buffer").
// A type added to msg::CatalogTypes appears here with no change, once it has its MessageFields.
#pragma once

#include <cstdint>
#include <span>

#include "firmware_like/msg/field_info.hpp"

namespace traverse::ocu {

struct DescribedType {
  std::uint16_t id;
  const char* type_name;  // as config files name it
  std::uint32_t size;
  const char* schema_name;  // MessageFields<T>::kName
  std::span<const msg::FieldInfo> fields;
};

std::span<const DescribedType> described_types();
// The entry for `id`, or null for a type this build does not know or cannot describe.
const DescribedType* find_described_type(std::uint16_t id);

}  // namespace traverse::ocu
