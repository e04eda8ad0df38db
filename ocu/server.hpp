// The operator station's HTTP and WebSocket server, with civetweb (docs/decisions.md "The
// operator station's web server"): the page and its scripts from ocu/web, @noble/hashes from
// ocu/node_modules, and the Foxglove WebSocket protocol (ocu/foxglove_protocol.hpp) for the page
// and for Foxglove itself (DESIGN.md section 9; paper section 6). Each client has its own sender
// thread and, per subscription, a bounded mailbox: a slow client loses older messages (of a big
// topic it keeps only the newest), never makes a queue grow, and never holds up the station's
// reading thread or another client. Commands a client publishes on /traverse/operator_command are
// forwarded unchanged by UDP to the vehicle (contract section 6); the vehicle judges them.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "ocu/station.hpp"

struct mg_context;
struct mg_connection;

namespace traverse::ocu {

inline constexpr const char* kOperatorCommandTopic = "/traverse/operator_command";

struct ServerOptions {
  std::string bind = "127.0.0.1";
  int port = 8765;         // 0: any free port (see port())
  std::string web_dir;     // index.html, app scripts
  std::string vendor_dir;  // @noble/hashes, served as /vendor/noble-hashes/
  std::string name = "traverse-ocu";
  // Viewing needs the operator key: a client connects with ?view=<view_token(key)>.
  bool view_needs_key = false;
  std::string view_token;       // hex, when view_needs_key
  std::string operator_listen;  // UDP "a.b.c.d:port" commands go to; empty: refused
  int threads = 24;             // civetweb workers; each open WebSocket holds one
};

// Messages kept per subscription for a client that reads slower than they come.
inline constexpr std::size_t kMailboxSmall = 32;
inline constexpr std::size_t kMailboxBig = 1;  // latest only

class Server final : public Sink {
 public:
  explicit Server(Station& station);
  ~Server() override;
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  bool start(const ServerOptions& options, std::string& error);
  void stop();
  int port() const { return port_; }

  // Sink: from the station's thread.
  bool wanted(std::uint32_t topic) const override;
  void publish(const Outgoing& message) override;
  void set_advertised(std::uint32_t topic, bool advertised) override;

  // Counters for tests and the log.
  std::uint64_t commands_forwarded() const { return forwarded_.load(); }
  std::uint64_t messages_dropped() const { return dropped_.load(); }
  std::size_t client_count() const;

  // civetweb's callbacks (public only so the C trampolines can reach them).
  struct Client;
  int on_connect(const mg_connection* conn);
  void on_ready(mg_connection* conn);
  int on_data(mg_connection* conn, int flags, char* data, std::size_t size);
  void on_close(const mg_connection* conn);
  int on_vendor(mg_connection* conn);

 private:
  void handle_text(Client& client, std::string_view text);
  void handle_binary(Client& client, std::span<const std::byte> message);
  void send_control(Client& client, std::string text);
  void sender_loop(Client* client);
  bool forward_command(std::span<const std::byte> datagram, std::string& error);

  Station& station_;
  ServerOptions options_;
  mg_context* context_ = nullptr;
  int port_ = 0;
  int udp_fd_ = -1;
  std::mutex udp_mutex_;

  mutable std::mutex clients_mutex_;
  std::vector<std::shared_ptr<Client>> clients_;
  std::vector<bool> advertised_;               // per topic id - 1; under clients_mutex_
  std::vector<std::atomic<int>> subscribers_;  // per topic id - 1
  std::atomic<std::uint64_t> forwarded_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<int> next_client_id_{1};
  std::string session_id_;
};

// The hex token a viewer shows when viewing needs the key: HMAC-SHA-256(key, "traverse-ocu view").
std::string view_token(std::span<const std::byte> key);

}  // namespace traverse::ocu
