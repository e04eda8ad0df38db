// The field metadata of every catalog and kernel message against the compiler's layout: rows in
// offset order, inside the struct, not overlapping, every byte described except the padding the
// compiler adds (and that padding is the known amount), names unique. A member added to a struct
// without a row fails here (and in the header's static_assert).
#include "firmware_like/msg/field_info.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <string_view>

#include "firmware_like/msg/catalog.hpp"
#include "firmware_like/msg/kernel_message_fields.hpp"

namespace traverse::msg {
namespace {

// Padding the compiler adds, by type: PlannerGrid's 201 x 201 bytes of cells end 7 bytes short
// of its 8-byte alignment. Every other message spells its spare bytes out as `reserved`.
std::size_t expected_padding(std::string_view name) {
  return name == "PlannerGrid" ? 7 : 0;
}

template <Described T>
void expect_layout_matches(std::set<std::string>& checked) {
  const std::span<const FieldInfo> rows = fields<T>();
  const std::string name = described_name<T>();
  SCOPED_TRACE(name);
  checked.insert(name);
  ASSERT_FALSE(rows.empty());
  std::size_t end = 0;
  std::size_t gaps = 0;
  std::set<std::string_view> names;
  for (const FieldInfo& f : rows) {
    SCOPED_TRACE(f.name);
    EXPECT_GE(f.offset, end) << "out of order or overlapping";
    EXPECT_LE(f.offset + f.size, sizeof(T));
    EXPECT_EQ(f.offset % f.align, 0u);
    EXPECT_EQ(f.size % f.count, 0u);
    EXPECT_TRUE(names.insert(f.name).second) << "duplicate name";
    gaps += f.offset - end;
    end = f.offset + f.size;
    if (f.kind == FieldKind::kStruct) {
      EXPECT_FALSE(f.struct_fields.empty());
    }
  }
  gaps += sizeof(T) - end;
  EXPECT_EQ(gaps, expected_padding(name));
  EXPECT_EQ(padding_bytes(rows, sizeof(T)), expected_padding(name));
  EXPECT_EQ(check_layout<T>().error, LayoutError::kNone) << "row " << check_layout<T>().field;
}

// Every catalog type must carry rows: one without them fails to compile here.
template <class T>
void expect_catalog_type_described(std::set<std::string>& checked) {
  static_assert(Described<T>, "a catalog message without field rows (firmware_like/msg)");
  expect_layout_matches<T>(checked);
}

template <class... T>
void expect_all_described(TypeList<T...>, std::set<std::string>& checked) {
  (expect_catalog_type_described<T>(checked), ...);
}

TEST(FieldInfo, EveryCatalogAndKernelMessageIsFullyDescribed) {
  std::set<std::string> checked;
  expect_all_described(CatalogTypes{}, checked);
  expect_layout_matches<rcs::NodeCommand>(checked);
  expect_layout_matches<rcs::NodeStatus>(checked);
  expect_layout_matches<rcs::HierarchyStatus>(checked);
  // The element structs of the arrays.
  expect_layout_matches<CostCell>(checked);
  expect_layout_matches<LabelledPoint>(checked);
  expect_layout_matches<Waypoint>(checked);
  expect_layout_matches<rcs::HierarchyEntry>(checked);
  expect_layout_matches<GroupTiming>(checked);
  expect_layout_matches<NodeTiming>(checked);
  EXPECT_EQ(checked.size(), 18u + 3u + 6u);  // the catalog, the kernel, the element structs
}

TEST(FieldInfo, KindsCountsAndOffsetsComeFromTheMembers) {
  const auto command = fields<rcs::NodeCommand>();
  ASSERT_EQ(command.size(), 4u);
  EXPECT_EQ(command[1].kind, FieldKind::kU16);
  EXPECT_TRUE(command[1].is_enum);
  EXPECT_EQ(command[3].kind, FieldKind::kI32);
  EXPECT_EQ(command[3].offset, 8u);
  EXPECT_EQ(command[3].count, 4u);
  EXPECT_EQ(command[3].size, 16u);

  const auto status = fields<rcs::NodeStatus>();
  EXPECT_EQ(std::string_view(status[10].name), "name");
  EXPECT_EQ(status[10].kind, FieldKind::kChar);
  EXPECT_EQ(status[10].count, rcs::kNodeNameLength);

  const auto layers = fields<MapLayers>();
  EXPECT_EQ(layers.back().count, 6u * 200u * 200u);  // both extents
  EXPECT_EQ(layers.back().offset, 48u);

  const auto batch = fields<CostCellBatch>();
  EXPECT_EQ(batch.back().kind, FieldKind::kStruct);
  EXPECT_EQ(std::string_view(batch.back().struct_name), "CostCell");
  EXPECT_EQ(batch.back().count, kCostCellBatchCapacity);
  EXPECT_EQ(batch.back().struct_fields.size(), fields<CostCell>().size());

  EXPECT_EQ(fields<LocalPose>()[2].kind, FieldKind::kF64);
  EXPECT_EQ(std::string_view(fields<LocalPose>()[2].unit), "m");
  EXPECT_EQ(fields<GlobalPose>()[10].kind, FieldKind::kF32);
}

// Structs of the shapes the check has to catch, each described with a row left out or wrong.
struct ThreeBytes {
  std::uint8_t a = 0;
  std::uint8_t b = 0;
  std::uint16_t c = 0;
};
struct Wide {
  std::uint8_t tag = 0;
  double value = 0.0;
  std::uint32_t count = 0;
};

TEST(FieldInfo, CheckFindsWhatARowLeftOutOrWrongDoes) {
  const FieldInfo wide[] = {
      TRAVERSE_MSG_FIELD(Wide, tag, "", "t"),
      TRAVERSE_MSG_FIELD(Wide, value, "m", "v"),
      TRAVERSE_MSG_FIELD(Wide, count, "", "n"),
  };
  const LayoutCheck complete = check_layout(wide, sizeof(Wide), alignof(Wide));
  EXPECT_EQ(complete.error, LayoutError::kNone);
  EXPECT_EQ(padding_bytes(wide, sizeof(Wide)), 7u + 4u);  // before value, and at the end

  const FieldInfo no_value[] = {wide[0], wide[2]};
  EXPECT_EQ(check_layout(no_value, sizeof(Wide), alignof(Wide)).error, LayoutError::kUndescribed);
  EXPECT_EQ(check_layout(no_value, sizeof(Wide), alignof(Wide)).field, 1u);

  const FieldInfo no_count[] = {wide[0], wide[1]};
  const LayoutCheck tail = check_layout(no_count, sizeof(Wide), alignof(Wide));
  EXPECT_EQ(tail.error, LayoutError::kUndescribed);
  EXPECT_EQ(tail.field, 2u);

  const FieldInfo swapped[] = {wide[1], wide[0], wide[2]};
  EXPECT_EQ(check_layout(swapped, sizeof(Wide), alignof(Wide)).error, LayoutError::kOutOfOrder);

  FieldInfo renamed[] = {wide[0], wide[1], wide[2]};
  renamed[2].name = "tag";
  EXPECT_EQ(check_layout(renamed, sizeof(Wide), alignof(Wide)).error, LayoutError::kDuplicateName);

  FieldInfo grown[] = {wide[0], wide[1], wide[2]};
  grown[1].size = 12;
  EXPECT_EQ(check_layout(grown, sizeof(Wide), alignof(Wide)).error, LayoutError::kOverlap);

  const FieldInfo none[1] = {wide[0]};
  EXPECT_EQ(check_layout(std::span<const FieldInfo>(none, 0), 8, 8).error, LayoutError::kNoFields);

  // A byte-sized row left out before a two-byte row looks like alignment padding to the check;
  // the expected-padding figure of the catalog test is what catches it.
  const FieldInfo no_b[] = {
      TRAVERSE_MSG_FIELD(ThreeBytes, a, "", "a"),
      TRAVERSE_MSG_FIELD(ThreeBytes, c, "", "c"),
  };
  EXPECT_EQ(check_layout(no_b, sizeof(ThreeBytes), alignof(ThreeBytes)).error, LayoutError::kNone);
  EXPECT_EQ(padding_bytes(no_b, sizeof(ThreeBytes)), 1u);
}

}  // namespace
}  // namespace traverse::msg
