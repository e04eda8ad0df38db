// Fuzzes the operator gate (planning/operator/operator_gate.hpp, docs/security.md): the check
// every operator command passes before any node sees it. An input is up to 8 commands; each is a
// mode byte, a time step and 120 bytes. Mode 0 gives the gate the bytes as a raw datagram (the
// attacker without the key); mode 1 seals them as an OperatorCommand with the right key and the
// next counter (a key holder sending nonsense), so mutations reach the command checks; mode 2
// replays the last sealed datagram. Rules: a raw or replayed datagram is never obeyed; every
// check is counted exactly once, as accepted or under one reason; what is obeyed is in range.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "firmware_like/msg/operator_messages.hpp"
#include "firmware_like/msg/vehicle_messages.hpp"
#include "firmware_like/rcs/wire.hpp"
#include "planning/operator/operator_gate.hpp"

namespace {

using namespace traverse;
using planning::operator_link::GateConfig;
using planning::operator_link::GateVerdict;
using planning::operator_link::OperatorGate;

constexpr std::array<rcs::MessageTypeInfo, 2> kTypes = {rcs::type_info_of<msg::OperatorCommand>(),
                                                        rcs::type_info_of<msg::DriveCommand>()};
constexpr int kBehaviours = 6;
constexpr std::size_t kChunk = 2 + sizeof(msg::OperatorCommand);

void require(bool rule) {
  if (!rule)
    std::abort();
}

std::uint64_t counted(const msg::OperatorLinkStatus& s) {
  std::uint64_t total = s.accepted;
  for (const std::uint64_t r : s.refused)
    total += r;
  return total;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rcs::WireKey key;
  key.id = 1;
  for (std::size_t i = 0; i < key.bytes.size(); ++i)
    key.bytes[i] = static_cast<std::byte>(i * 7 + 3);
  GateConfig config;
  config.control_lease_s = 10.0;
  config.stop_on_link_loss_s = 5.0;
  config.behaviour_count = kBehaviours;
  OperatorGate gate(key, config, kTypes);
  gate.add_channel("drive.command", msg::DriveCommand::kTypeId, msg::fields<msg::DriveCommand>(),
                   true);

  std::array<std::byte, 512> sealed{};
  std::size_t sealed_size = 0;
  std::uint64_t counter = 0;
  rcs::Nanos now = 0;
  for (std::size_t at = 0; at + kChunk <= size && at < 8 * kChunk; at += kChunk) {
    const std::uint8_t mode = data[at] % 3;
    now += static_cast<rcs::Nanos>(data[at + 1]) * 100'000'000;  // 0 to 25.5 s later
    gate.tick(now);
    const std::uint8_t* body = data + at + 2;
    std::array<std::byte, 512> raw{};
    std::span<const std::byte> datagram;
    if (mode == 1) {
      msg::OperatorCommand command;
      std::memcpy(&command, body, sizeof command);
      sealed_size =
          rcs::encode_authenticated_message(rcs::WireHeader{}, command, key, ++counter, sealed);
      require(sealed_size > 0);
      datagram = std::span<const std::byte>(sealed.data(), sealed_size);
    } else if (mode == 2 && sealed_size > 0) {
      datagram = std::span<const std::byte>(sealed.data(), sealed_size);
    } else {
      std::memcpy(raw.data(), body, sizeof(msg::OperatorCommand));
      datagram = std::span<const std::byte>(raw.data(), sizeof(msg::OperatorCommand));
    }
    const std::uint64_t before = counted(gate.status());
    const GateVerdict verdict = gate.check(datagram, now);
    require(counted(gate.status()) == before + 1);
    if (!verdict.accepted())
      continue;
    require(mode == 1);  // nobody without the key, and no replay, is ever obeyed
    const msg::OperatorCommand& c = verdict.command;
    require(c.operator_id != 0);
    if (c.verb == msg::OperatorVerb::kSetMissionGoal) {
      require(c.utm_zone >= 1 && c.utm_zone <= 60 && (c.north == 0 || c.north == 1));
      require(std::isfinite(c.easting_m) && std::isfinite(c.northing_m));
    }
    if (c.verb == msg::OperatorVerb::kBehaviourOverride)
      require(c.behaviour >= -1 && c.behaviour < kBehaviours);
    if (c.verb == msg::OperatorVerb::kEstop)
      require(gate.estop());
    if (c.verb == msg::OperatorVerb::kWriteBuffer)
      require(verdict.channel != nullptr && verdict.field != nullptr &&
              planning::operator_link::value_fits(verdict.field->kind, c.value));
  }
  return 0;
}
