#include "ocu/server.hpp"

#include <arpa/inet.h>
#include <civetweb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <deque>
#include <filesystem>
#include <map>
#include <thread>

#include "firmware_like/rcs/endpoint.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace traverse::ocu {

namespace {

constexpr std::size_t kMaxClientMessage = 1 << 20;  // a client's text or binary message
constexpr std::size_t kMaxControlQueue = 1024;      // text frames waiting for one client

Server& server_of(const mg_connection* conn) {
  return *static_cast<Server*>(mg_get_user_data(mg_get_context(conn)));
}

int connect_cb(const mg_connection* conn, void*) {
  return server_of(conn).on_connect(conn);
}
void ready_cb(mg_connection* conn, void*) {
  server_of(conn).on_ready(conn);
}
int data_cb(mg_connection* conn, int flags, char* data, std::size_t size, void*) {
  return server_of(conn).on_data(conn, flags, data, size);
}
void close_cb(const mg_connection* conn, void*) {
  server_of(conn).on_close(conn);
}
int vendor_cb(mg_connection* conn, void*) {
  return server_of(conn).on_vendor(conn);
}

std::string hex(std::span<const std::uint8_t> bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (const std::uint8_t b : bytes) {
    out += kHex[b >> 4];
    out += kHex[b & 15];
  }
  return out;
}

// The value of `key` in a query string ("a=1&view=abc"), or "".
std::string query_value(const char* query, std::string_view key) {
  if (query == nullptr)
    return {};
  std::string_view q(query);
  while (!q.empty()) {
    const std::size_t amp = q.find('&');
    const std::string_view pair = q.substr(0, amp);
    const std::size_t eq = pair.find('=');
    if (eq != std::string_view::npos && pair.substr(0, eq) == key)
      return std::string(pair.substr(eq + 1));
    if (amp == std::string_view::npos)
      break;
    q.remove_prefix(amp + 1);
  }
  return {};
}

bool equal_in_constant_time(std::string_view a, std::string_view b) {
  if (a.size() != b.size())
    return false;
  unsigned diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned>(a[i] ^ b[i]);
  return diff == 0;
}

std::uint64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::uint64_t>(t.tv_sec) * 1'000'000'000ULL +
         static_cast<std::uint64_t>(t.tv_nsec);
}

}  // namespace

std::string view_token(std::span<const std::byte> key) {
  static constexpr std::string_view kLabel = "traverse-ocu view";
  std::array<std::byte, rcs::kWireMacBytes> mac{};
  rcs::hmac_sha256(key, std::as_bytes(std::span(kLabel.data(), kLabel.size())), mac);
  std::array<std::uint8_t, rcs::kWireMacBytes> bytes{};
  std::memcpy(bytes.data(), mac.data(), mac.size());
  return hex(bytes);
}

struct Server::Client {
  struct Subscription {
    std::uint32_t topic = 0;
    std::size_t capacity = kMailboxSmall;
    std::deque<Outgoing> pending;
  };

  mg_connection* conn = nullptr;
  int id = 0;
  std::string address;
  bool authorized = true;

  std::mutex mutex;
  std::condition_variable wake;
  std::deque<std::string> control;                  // text frames, sent before data
  std::map<std::uint32_t, Subscription> subs;       // by subscription id
  std::map<std::uint32_t, std::uint32_t> by_topic;  // topic -> subscription id
  std::map<std::uint32_t, ClientChannel> channels;  // the client's advertised channels
  bool closing = false;
  bool close_after_control = false;
  std::thread sender;
  std::string partial;  // a fragmented message being reassembled
  int partial_opcode = 0;
};

Server::Server(Station& station) : station_(station), subscribers_(station.topics().size()) {
  for (const Topic& t : station.topics())
    advertised_.push_back(!t.replay_only);
}

Server::~Server() {
  stop();
}

bool Server::start(const ServerOptions& options, std::string& error) {
  options_ = options;
  if (!options_.operator_listen.empty()) {
    rcs::Ipv4Endpoint endpoint;
    if (!rcs::parse_ipv4_endpoint(options_.operator_listen, endpoint) || endpoint.port == 0) {
      error = "operator listen address " + options_.operator_listen + " is not a.b.c.d:port";
      return false;
    }
    udp_fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (udp_fd_ < 0) {
      error = std::string("UDP socket: ") + std::strerror(errno);
      return false;
    }
  }
  session_id_ = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
  mg_init_library(MG_FEATURES_WEBSOCKET);
  const std::string ports = options_.bind + ":" + std::to_string(options_.port);
  const std::string threads = std::to_string(options_.threads);
  const char* mg_options[] = {"listening_ports",
                              ports.c_str(),
                              "document_root",
                              options_.web_dir.c_str(),
                              "num_threads",
                              threads.c_str(),
                              "enable_directory_listing",
                              "no",
                              "enable_websocket_ping_pong",
                              "yes",
                              "websocket_timeout_ms",
                              "30000",
                              "additional_header",
                              "Cache-Control: no-store",
                              nullptr};
  mg_callbacks callbacks{};
  context_ = mg_start(&callbacks, this, mg_options);
  if (context_ == nullptr) {
    error = "cannot listen on " + ports + " (in use, or not an address of this machine)";
    return false;
  }
  mg_server_port bound[4] = {};
  if (mg_get_server_ports(context_, 4, bound) > 0)
    port_ = bound[0].port;
  static const char* kProtocols[] = {kFoxgloveSubprotocol};
  static mg_websocket_subprotocols subprotocols = {1, kProtocols};
  mg_set_websocket_handler_with_subprotocols(context_, "/", &subprotocols, connect_cb, ready_cb,
                                             data_cb, close_cb, nullptr);
  mg_set_request_handler(context_, "/vendor/", vendor_cb, nullptr);
  return true;
}

void Server::stop() {
  if (context_ != nullptr) {
    mg_stop(context_);  // closes every connection; on_close joins each sender
    context_ = nullptr;
  }
  if (udp_fd_ >= 0) {
    ::close(udp_fd_);
    udp_fd_ = -1;
  }
}

std::size_t Server::client_count() const {
  const std::lock_guard lock(clients_mutex_);
  return clients_.size();
}

bool Server::wanted(std::uint32_t topic) const {
  return topic >= 1 && topic <= subscribers_.size() && subscribers_[topic - 1].load() > 0;
}

void Server::set_advertised(std::uint32_t topic, bool advertised) {
  const Topic* t = station_.find_topic(topic);
  const std::lock_guard lock(clients_mutex_);
  if (t == nullptr || advertised_[topic - 1] == advertised)
    return;
  advertised_[topic - 1] = advertised;
  const std::string text = advertised ? advertise_json(std::span(&t->advert, 1))
                                      : unadvertise_json(std::span(&topic, 1));
  for (const auto& client : clients_) {
    if (!client->authorized)
      continue;
    if (!advertised) {
      // The channel is gone: its subscriptions end with it.
      const std::lock_guard client_lock(client->mutex);
      if (const auto it = client->by_topic.find(topic); it != client->by_topic.end()) {
        client->subs.erase(it->second);
        client->by_topic.erase(it);
        subscribers_[topic - 1].fetch_sub(1);
      }
    }
    send_control(*client, text);
  }
}

void Server::publish(const Outgoing& message) {
  const std::lock_guard lock(clients_mutex_);
  for (const auto& client : clients_) {
    const std::lock_guard client_lock(client->mutex);
    const auto it = client->by_topic.find(message.topic);
    if (it == client->by_topic.end())
      continue;
    Client::Subscription& sub = client->subs[it->second];
    while (sub.pending.size() >= sub.capacity) {
      sub.pending.pop_front();  // the client is behind: it loses the oldest, not the newest
      dropped_.fetch_add(1);
    }
    sub.pending.push_back(message);
    client->wake.notify_one();
  }
}

int Server::on_connect(const mg_connection*) {
  return 0;  // accept; a viewer without the key is told why once the socket is ready
}

void Server::on_ready(mg_connection* conn) {
  auto client = std::make_shared<Client>();
  client->conn = conn;
  client->id = next_client_id_.fetch_add(1);
  const mg_request_info* info = mg_get_request_info(conn);
  client->address = info != nullptr ? info->remote_addr : "?";
  if (options_.view_needs_key) {
    client->authorized = equal_in_constant_time(
        query_value(info != nullptr ? info->query_string : nullptr, "view"), options_.view_token);
  }
  mg_set_user_connection_data(conn, client.get());

  ServerInfo server_info;
  server_info.name = options_.name;
  server_info.session_id = session_id_;
  server_info.metadata = {{"vehicle", station_.vehicle().file.name},
                          {"view_needs_key", options_.view_needs_key ? "true" : "false"},
                          {"operator_command_topic", kOperatorCommandTopic},
                          {"parameters", "read-only"}};
  if (client->authorized) {
    server_info.capabilities = {"clientPublish", "parameters"};
    server_info.supported_encodings = {kWireEncoding};
  }
  send_control(*client, server_info_json(server_info));
  // The advertisement and the client's place in the list under one lock, so a replay-only
  // topic advertised or taken back meanwhile is told to it exactly once.
  std::unique_lock list_lock(clients_mutex_);
  if (client->authorized) {
    std::vector<ChannelAdvert> adverts;
    for (const Topic& t : station_.topics()) {
      if (advertised_[t.advert.id - 1])
        adverts.push_back(t.advert);
    }
    send_control(*client, advertise_json(adverts));
  } else {
    send_control(*client, status_json(StatusLevel::kError,
                                      "this station needs the operator key to view: connect with "
                                      "?view=TOKEN (docs/ocu.md \"Keys\")"));
    const std::lock_guard lock(client->mutex);
    client->close_after_control = true;
  }
  client->sender = std::thread(&Server::sender_loop, this, client.get());
  clients_.push_back(client);
  list_lock.unlock();
  station_.log(LogLevel::kInfo, "client " + std::to_string(client->id) + " connected from " +
                                    client->address +
                                    (client->authorized ? "" : " (refused: no view key)"));
}

void Server::on_close(const mg_connection* conn) {
  auto* raw = static_cast<Client*>(mg_get_user_connection_data(conn));
  if (raw == nullptr)
    return;
  std::shared_ptr<Client> client;
  {
    const std::lock_guard lock(clients_mutex_);
    for (auto it = clients_.begin(); it != clients_.end(); ++it) {
      if (it->get() == raw) {
        client = *it;
        clients_.erase(it);
        break;
      }
    }
  }
  if (!client)
    return;
  {
    const std::lock_guard lock(client->mutex);
    client->closing = true;
    for (const auto& [id, sub] : client->subs)
      subscribers_[sub.topic - 1].fetch_sub(1);
    client->subs.clear();
    client->by_topic.clear();
  }
  client->wake.notify_all();
  if (client->sender.joinable())
    client->sender.join();
  station_.log(LogLevel::kInfo, "client " + std::to_string(client->id) + " disconnected");
}

int Server::on_data(mg_connection* conn, int flags, char* data, std::size_t size) {
  auto* client = static_cast<Client*>(mg_get_user_connection_data(conn));
  if (client == nullptr)
    return 1;
  const int opcode = flags & 0x0F;
  const bool fin = (flags & 0x80) != 0;
  if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE)
    return 0;
  if (opcode == MG_WEBSOCKET_OPCODE_PING || opcode == MG_WEBSOCKET_OPCODE_PONG)
    return 1;
  if (opcode != MG_WEBSOCKET_OPCODE_CONTINUATION) {
    client->partial.clear();
    client->partial_opcode = opcode;
  }
  if (client->partial.size() + size > kMaxClientMessage) {
    send_control(*client, status_json(StatusLevel::kError, "message over 1 MiB refused"));
    client->partial.clear();
    return 1;
  }
  client->partial.append(data, size);
  if (!fin)
    return 1;
  if (!client->authorized)
    return 1;  // it was told why; nothing it sends is acted on
  if (client->partial_opcode == MG_WEBSOCKET_OPCODE_TEXT) {
    handle_text(*client, client->partial);
  } else if (client->partial_opcode == MG_WEBSOCKET_OPCODE_BINARY) {
    handle_binary(*client,
                  std::as_bytes(std::span(client->partial.data(), client->partial.size())));
  }
  client->partial.clear();
  return 1;
}

void Server::handle_text(Client& client, std::string_view text) {
  const ClientRequest request = parse_client_text(text);
  switch (request.op) {
    case ClientOp::kMalformed:
      send_control(client, status_json(StatusLevel::kError, "refused: " + request.error));
      return;
    case ClientOp::kUnknown:
      send_control(client, status_json(StatusLevel::kWarning,
                                       "op \"" + request.op_name + "\" is not supported here"));
      return;
    case ClientOp::kSubscribe: {
      for (const Subscription& s : request.subscriptions) {
        const Topic* topic = station_.find_topic(s.channel_id);
        // Held to the end of this subscription, so a topic taken back meanwhile is not joined.
        const std::lock_guard list_lock(clients_mutex_);
        if (topic == nullptr || !advertised_[s.channel_id - 1]) {
          send_control(client, status_json(StatusLevel::kError, "subscribe: no channel " +
                                                                    std::to_string(s.channel_id)));
          continue;
        }
        std::uint64_t stamp = 0;
        const std::shared_ptr<const std::string> last =
            topic->keep_last ? station_.last_message(s.channel_id, stamp) : nullptr;
        const std::lock_guard lock(client.mutex);
        if (client.subs.count(s.id) != 0) {
          client.control.push_back(
              status_json(StatusLevel::kError,
                          "subscribe: subscription id " + std::to_string(s.id) + " is in use"));
          client.wake.notify_one();
          continue;
        }
        if (client.by_topic.count(s.channel_id) != 0) {
          client.control.push_back(status_json(
              StatusLevel::kError,
              "subscribe: already subscribed to channel " + std::to_string(s.channel_id)));
          client.wake.notify_one();
          continue;
        }
        Client::Subscription sub;
        sub.topic = s.channel_id;
        sub.capacity = topic->big ? kMailboxBig : kMailboxSmall;
        // The newest message at once, so a panel is not empty until the next change.
        if (last)
          sub.pending.push_back(Outgoing{s.channel_id, stamp, last});
        client.subs[s.id] = std::move(sub);
        client.by_topic[s.channel_id] = s.id;
        subscribers_[s.channel_id - 1].fetch_add(1);
        client.wake.notify_one();
      }
      return;
    }
    case ClientOp::kUnsubscribe: {
      const std::lock_guard lock(client.mutex);
      for (const std::uint32_t id : request.ids) {
        const auto it = client.subs.find(id);
        if (it == client.subs.end())
          continue;
        subscribers_[it->second.topic - 1].fetch_sub(1);
        client.by_topic.erase(it->second.topic);
        client.subs.erase(it);
      }
      return;
    }
    case ClientOp::kAdvertise: {
      for (const ClientChannel& c : request.channels) {
        if (c.topic != kOperatorCommandTopic || c.encoding != kWireEncoding) {
          send_control(client, status_json(StatusLevel::kError,
                                           "advertise: only " + std::string(kOperatorCommandTopic) +
                                               " with encoding " + kWireEncoding +
                                               " can be published (refused " + c.topic + ")"));
          continue;
        }
        const std::lock_guard lock(client.mutex);
        client.channels[c.id] = c;
      }
      return;
    }
    case ClientOp::kUnadvertise: {
      const std::lock_guard lock(client.mutex);
      for (const std::uint32_t id : request.ids)
        client.channels.erase(id);
      return;
    }
    case ClientOp::kGetParameters:
    case ClientOp::kSetParameters: {
      const std::vector<ParameterValue>& all = station_.parameters();
      std::vector<ParameterValue> chosen;
      if (request.parameter_names.empty() && request.op == ClientOp::kGetParameters) {
        chosen = all;
      } else {
        for (const std::string& name : request.parameter_names) {
          for (const ParameterValue& p : all) {
            if (p.name == name)
              chosen.push_back(p);
          }
        }
      }
      if (request.op == ClientOp::kSetParameters) {
        send_control(client,
                     status_json(StatusLevel::kError,
                                 "parameters are read-only here (the values the vehicle started "
                                 "with); change a value with an authenticated write_buffer "
                                 "command or in the config file"));
        if (!request.request_id)
          return;
      }
      send_control(client, parameter_values_json(chosen, request.request_id));
      return;
    }
    case ClientOp::kSubscribeParameterUpdates:
    case ClientOp::kUnsubscribeParameterUpdates:
      send_control(client,
                   status_json(StatusLevel::kWarning,
                               "parameter updates are not published: the values are those the "
                               "vehicle started with"));
      return;
  }
}

void Server::handle_binary(Client& client, std::span<const std::byte> message) {
  const ClientPublish publish = parse_client_binary(message);
  if (!publish.ok) {
    send_control(client, status_json(StatusLevel::kError, "refused: " + publish.error));
    return;
  }
  {
    const std::lock_guard lock(client.mutex);
    if (client.channels.count(publish.channel_id) == 0) {
      client.control.push_back(status_json(
          StatusLevel::kError, "publish on channel " + std::to_string(publish.channel_id) +
                                   ", which this client has not advertised"));
      client.wake.notify_one();
      return;
    }
  }
  std::string error;
  if (!forward_command(publish.payload, error)) {
    send_control(client, status_json(StatusLevel::kError, "command not forwarded: " + error));
    station_.log(LogLevel::kWarning,
                 "client " + std::to_string(client.id) + ": command not forwarded: " + error);
  }
}

bool Server::forward_command(std::span<const std::byte> datagram, std::string& error) {
  if (udp_fd_ < 0) {
    error = "the vehicle file names no [operator] listen address";
    return false;
  }
  if (datagram.empty() || datagram.size() > rcs::kWireMaxDatagram) {
    error = "a datagram is 1 to 65507 bytes";
    return false;
  }
  rcs::Ipv4Endpoint endpoint;
  rcs::parse_ipv4_endpoint(options_.operator_listen, endpoint);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(endpoint.port);
  to.sin_addr.s_addr = htonl(endpoint.address);
  const std::lock_guard lock(udp_mutex_);
  const ssize_t sent = ::sendto(udp_fd_, datagram.data(), datagram.size(), 0,
                                reinterpret_cast<const sockaddr*>(&to), sizeof(to));
  if (sent != static_cast<ssize_t>(datagram.size())) {
    error = std::string("sendto ") + options_.operator_listen + ": " + std::strerror(errno);
    return false;
  }
  forwarded_.fetch_add(1);
  return true;
}

void Server::send_control(Client& client, std::string text) {
  const std::lock_guard lock(client.mutex);
  if (client.control.size() >= kMaxControlQueue) {
    // A client that never reads its replies is not given memory for them.
    client.closing = true;
  } else {
    client.control.push_back(std::move(text));
  }
  client.wake.notify_one();
}

void Server::sender_loop(Client* client) {
  std::string frame;
  std::unique_lock lock(client->mutex);
  while (true) {
    client->wake.wait(lock, [client] {
      if (client->closing || !client->control.empty())
        return true;
      for (const auto& [id, sub] : client->subs) {
        if (!sub.pending.empty())
          return true;
      }
      return false;
    });
    if (client->closing)
      return;
    if (!client->control.empty()) {
      const std::string text = std::move(client->control.front());
      client->control.pop_front();
      const bool close_now = client->close_after_control && client->control.empty();
      lock.unlock();
      const int rc =
          mg_websocket_write(client->conn, MG_WEBSOCKET_OPCODE_TEXT, text.data(), text.size());
      if (close_now)
        mg_websocket_write(client->conn, MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE, "", 0);
      lock.lock();
      if (rc <= 0)
        client->closing = true;
      continue;
    }
    // One message per subscription per pass, so a busy topic cannot starve the others.
    std::vector<std::pair<std::uint32_t, Outgoing>> batch;
    for (auto& [id, sub] : client->subs) {
      if (sub.pending.empty())
        continue;
      batch.emplace_back(id, std::move(sub.pending.front()));
      sub.pending.pop_front();
    }
    lock.unlock();
    bool ok = true;
    for (const auto& [id, message] : batch) {
      frame.resize(kMessageDataHeaderSize + message.payload->size());
      write_message_data_header(frame.data(), id,
                                message.stamp_ns != 0 ? message.stamp_ns : monotonic_ns());
      std::memcpy(frame.data() + kMessageDataHeaderSize, message.payload->data(),
                  message.payload->size());
      if (mg_websocket_write(client->conn, MG_WEBSOCKET_OPCODE_BINARY, frame.data(),
                             frame.size()) <= 0) {
        ok = false;
        break;
      }
    }
    lock.lock();
    if (!ok)
      client->closing = true;
  }
}

int Server::on_vendor(mg_connection* conn) {
  const mg_request_info* info = mg_get_request_info(conn);
  const std::string uri = info->local_uri != nullptr ? info->local_uri : "";
  // /vendor/noble-hashes/<path>, inside vendor_dir only.
  static constexpr std::string_view kPrefix = "/vendor/noble-hashes/";
  if (!uri.starts_with(kPrefix)) {
    mg_send_http_error(conn, 404, "%s", "not found");
    return 404;
  }
  const std::string rest = uri.substr(kPrefix.size());
  if (rest.empty() || rest.find("..") != std::string::npos || options_.vendor_dir.empty()) {
    mg_send_http_error(conn, 404, "%s", "not found");
    return 404;
  }
  const std::string path = options_.vendor_dir + "/" + rest;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    mg_send_http_error(conn, 404, "%s", "not found");
    return 404;
  }
  const bool script = rest.ends_with(".js") || rest.ends_with(".mjs");
  mg_send_mime_file(conn, path.c_str(), script ? "text/javascript" : nullptr);
  return 200;
}

}  // namespace traverse::ocu
