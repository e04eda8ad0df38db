// One board's end of the board split (paper section 2: one board per eye and a planning board,
// joined by Ethernet; DESIGN.md section 4, NML's role): one UDP socket bound at the board's
// address, a ChannelBridgeSender for every channel written here and read on another board, and a
// ChannelBridgeReceiver for every channel read here and written on another board. Datagrams are
// routed to their receiver by the wire header's channel id; each receiver refuses every peer but
// the board that writes its channel and, with the split's key (docs/security.md "The channel
// bridge"), every datagram without a right MAC and a new counter. Built at start-up; cycle()
// never allocates, blocks or throws. See docs/udp.md "Board links".
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "drivers/udp/channel_bridge.hpp"
#include "drivers/udp/udp_socket.hpp"

namespace traverse::drivers::udp {

struct BridgeLinkCounters {
  std::uint64_t unrouted = 0;   // a datagram for a channel id no receiver here has
  std::uint64_t truncated = 0;  // longer than any datagram the wire format allows
  std::uint64_t receive_errors = 0;
};

class BridgeLink {
 public:
  // Start-up: binds the board's socket (receive and send buffers sized for bursts of a few
  // hundred kilobytes). False with `error` naming the address and the reason.
  bool open(const UdpEndpoint& local, std::string& error);
  // Start-up: one channel each way. `name` is the channel's, for reports.
  bool add_sender(const std::string& name, const rcs::ChannelCore& core,
                  const BridgeSenderConfig& config, std::string& error);
  bool add_receiver(const std::string& name, const rcs::ChannelCore& core,
                    const BridgeReceiverConfig& config, std::string& error);

  // Cycle path: drains the socket (at most max_datagrams) into the receivers, then sends what is
  // new in the sent channels. Authenticated receivers see the writer board's restart in its
  // counter's epoch. A plain receiver that has accepted nothing for kPeerRestartQuiet and then
  // gets an older sequence from its writer board takes it as that board's restart (its channels
  // begin again at the first generation): it resets the sequence, accepts, and counts a peer
  // restart. Within the quiet time an older sequence stays refused as stale. (A replay could
  // trigger that rule: which is why the split always runs authenticated.)
  void cycle(rcs::Nanos now, std::uint32_t max_datagrams = 256);
  static constexpr rcs::Nanos kPeerRestartQuiet = rcs::kNanosPerSecond;

  std::size_t senders() const { return senders_.size(); }
  std::size_t receivers() const { return receivers_.size(); }
  const ChannelBridgeReceiver& receiver(std::size_t i) const { return receivers_[i]->bridge; }
  const ChannelBridgeSender& sender(std::size_t i) const { return senders_[i]->bridge; }
  const std::string& receiver_name(std::size_t i) const { return receivers_[i]->name; }
  std::uint64_t peer_restarts(std::size_t i) const {
    return receivers_[i]->peer_restarts + receivers_[i]->bridge.counters().peer_restarts;
  }
  const std::string& sender_name(std::size_t i) const { return senders_[i]->name; }
  const BridgeLinkCounters& counters() const { return counters_; }
  const UdpSocket& socket() const { return socket_; }
  // Every datagram refused here, over all receivers (wrong peer, bad format, wrong channel or
  // type, stale; not authenticated, unknown key, bad MAC, replayed) plus the unrouted and
  // truncated ones.
  std::uint64_t refused() const;
  // Shut-down: one line per channel with something to say (sent, accepted, lost, refused by
  // reason), for the vehicle image's report. May allocate.
  std::string report() const;

 private:
  struct Sender {
    std::string name;
    ChannelBridgeSender bridge;
  };
  struct Receiver {
    std::string name;
    std::uint16_t channel_id = 0;
    ChannelBridgeReceiver bridge;
    rcs::Nanos last_accepted_at = 0;
    std::uint64_t peer_restarts = 0;
  };
  UdpSocket socket_;
  std::vector<std::unique_ptr<Sender>> senders_;
  std::vector<std::unique_ptr<Receiver>> receivers_;
  std::unique_ptr<std::byte[]> buffer_;
  BridgeLinkCounters counters_{};
};

}  // namespace traverse::drivers::udp
