// The operator link node (paper section 6: the operator gives goals, pauses, stops, overrides a
// behaviour and writes buffers; DESIGN.md sections 4 and 9; docs/security.md): the vehicle image's
// end of the operator station's command link. Each cycle it drains at most a fixed number of
// datagrams from a non-blocking UDP socket, has the operator gate check each one, and turns what
// is accepted into effects: start, stop and set_goal go to the BG2 supervisor (through
// SupervisorCommands), e-stop, pause and behaviour override go to BG0 comms and the BG1 follower on
// the latest-value channel "operator.state", a buffer write goes to its channel. It publishes the
// link's status on "operator.link" whenever it changes and at least once a second, and hands the
// counter's high-water mark to the background saver whenever it rises (never written in a cycle).
// It runs just before BG0 comms in comms' rate group, so an e-stop reaches the wheels in the
// cycle after it arrives. Start-up may allocate; run_cycle does not.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "drivers/udp/udp_socket.hpp"
#include "firmware_like/msg/command_verbs.hpp"
#include "firmware_like/msg/operator_messages.hpp"
#include "firmware_like/rcs/background_saver.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/periodic.hpp"
#include "firmware_like/rcs/saved_file.hpp"
#include "planning/operator/operator_gate.hpp"

namespace traverse::planning::nodes {

// Datagrams taken from the socket per cycle at most, so a flood cannot hold the cycle; the rest
// wait in the socket's buffer (or are dropped by the kernel when it fills).
constexpr int kOperatorMaxDatagramsPerCycle = 16;
// An OperatorCommand datagram is 200 bytes; anything larger is malformed.
constexpr std::size_t kOperatorMaxDatagram = 512;
constexpr std::uint16_t kOperatorCounterVersion = 1;
constexpr rcs::Nanos kOperatorStatusPeriod = rcs::kNanosPerSecond;
constexpr std::size_t kOperatorMaxWritable = 8;

// The BG2 supervisor's operator commands (the controller board's one writer of
// "supervisor.command"). Each returns false when it cannot write now; the node tries again next
// cycle.
class SupervisorCommands {
 public:
  virtual ~SupervisorCommands() = default;
  virtual bool start() = 0;
  virtual bool stop() = 0;
  virtual bool set_goal(const msg::GoalArgs& goal) = 0;
};

struct OperatorLinkConfig {
  std::string listen = "127.0.0.1:47200";  // UDP address commands arrive on
  operator_link::GateConfig gate;
  std::string counter_file;  // the high-water mark across restarts ("": not kept)
  int max_datagrams_per_cycle = kOperatorMaxDatagramsPerCycle;
};

struct OperatorLinkCounters {
  std::uint64_t datagrams = 0;
  std::uint64_t truncated = 0;  // longer than kOperatorMaxDatagram (refused as malformed)
  std::uint64_t receive_errors = 0;
  std::uint64_t counter_saves = 0;  // high-water marks handed to the saver
  std::uint64_t counter_save_failures = 0;
  std::uint64_t effects_retried = 0;  // supervisor commands that waited a cycle
};

class OperatorLinkNode : public rcs::Periodic {
 public:
  OperatorLinkNode(const rcs::WireKey& key, const OperatorLinkConfig& config,
                   std::span<const rcs::MessageTypeInfo> known_types);

  const char* name() const override { return "operator"; }

  // Start-up: loads the counter file (a missing one starts from 0; a damaged one is an error:
  // starting from 0 would let old commands be replayed), binds the socket. False with one line.
  bool open(std::string& error);
  // Start-up, before saver.start(): a slot for the counter file.
  bool use_saver(rcs::BackgroundSaver& saver);
  // Start-up: the channels write_buffer may name (all of the controller's), each writable only
  // when `writer` is given (the node is then that channel's one writer).
  bool add_channel(std::string_view name, std::uint16_t type_id,
                   std::span<const msg::FieldInfo> fields, rcs::ChannelCore* writer);
  void bind(rcs::ChannelWriter<msg::OperatorState> state,
            rcs::ChannelWriter<msg::OperatorLinkStatus> link, SupervisorCommands* supervisor) {
    state_out_ = state;
    link_out_ = link;
    supervisor_ = supervisor;
  }

  void run_cycle(const rcs::CycleContext& context) override;

  // Where it listens (after open(): the bound port when the file said 0).
  drivers::udp::UdpEndpoint local_endpoint() const { return socket_.local_endpoint(); }
  const operator_link::OperatorGate& gate() const { return gate_; }
  const OperatorLinkCounters& counters() const { return counters_; }
  const msg::OperatorState& last_state() const { return state_; }

 private:
  void obey(const operator_link::GateVerdict& verdict);
  void run_pending();
  void save_counter();
  std::size_t encode_counter(std::span<std::byte> buffer);

  struct Writable {
    std::array<char, msg::kOperatorChannelChars> name{};
    rcs::ChannelCore* core = nullptr;
    std::unique_ptr<std::byte[]> message;  // the last value written (zero at start)
  };

  OperatorLinkConfig config_;
  std::span<const rcs::MessageTypeInfo> known_types_;
  operator_link::OperatorGate gate_;
  std::uint32_t key_id_ = 0;
  drivers::udp::UdpSocket socket_;
  std::array<std::byte, kOperatorMaxDatagram> datagram_{};
  rcs::ChannelWriter<msg::OperatorState> state_out_;
  rcs::ChannelWriter<msg::OperatorLinkStatus> link_out_;
  SupervisorCommands* supervisor_ = nullptr;
  std::array<Writable, kOperatorMaxWritable> writable_{};
  std::size_t writable_count_ = 0;

  // Supervisor commands accepted but not yet written (the writer was busy).
  bool start_pending_ = false;
  bool stop_pending_ = false;
  bool goal_pending_ = false;
  msg::GoalArgs goal_;

  rcs::BackgroundSaver* saver_ = nullptr;
  rcs::SaverSlot slot_;
  std::uint64_t saved_counter_ = 0;  // the last high-water mark handed to the saver

  msg::OperatorState state_;
  msg::OperatorLinkStatus published_;
  rcs::Nanos published_at_ = -1;
  OperatorLinkCounters counters_;
};

// The counter file's payload: key id (u32), zero (u32), counter (u64), little-endian.
constexpr std::size_t kOperatorCounterPayload = 16;
rcs::SavedResult load_operator_counter(const std::string& path, std::uint32_t key_id,
                                       std::uint64_t& counter);

}  // namespace traverse::planning::nodes
