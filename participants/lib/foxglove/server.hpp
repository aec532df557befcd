// A Foxglove WebSocket server (protocol.hpp) on websocketpp over standalone Asio (Debian's
// libwebsocketpp-dev and libasio-dev; the library foxglove_bridge itself is built on). One
// thread runs the sockets; publish() may be called from any thread and never blocks on a
// client: each client has a bounded queue of outgoing frames (max_queue_messages and
// max_queue_bytes), the oldest frame dropped and counted when it is full, and frames leave
// the queue only while the socket's own buffer holds less than max_socket_buffer_bytes. A
// client that stops reading therefore costs at most its queue, and the DDS threads that
// publish never wait for it.
//
// Bad input is rejected and counted, never a crash: a client that offers no
// foxglove.websocket.v1 subprotocol is refused at the handshake; malformed JSON, an unknown
// channel or subscription, a binary frame (this server offers no client publishing) get a
// status message naming the problem; a frame larger than max_incoming_bytes closes that
// connection (1009, message too big); a client that disconnects mid-frame is just gone.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "participants/lib/foxglove/protocol.hpp"

namespace vlrr::foxglove {

struct ServerOptions {
  std::string address = "127.0.0.1";  // localhost by default; "0.0.0.0" for a lab network
  uint16_t port = 8765;               // 0: any free port (see Server::port())
  std::string name = "vlrr-foxglove-bridge";
  std::size_t max_queue_messages = 2000;        // per client
  std::size_t max_queue_bytes = 16u << 20;      // per client
  std::size_t max_socket_buffer_bytes = 1u << 20;  // per client: beyond this, frames wait in the queue
  std::size_t max_incoming_bytes = 64u << 10;   // a client frame larger than this closes the connection
};

struct ClientStats {
  std::string remote;     // "127.0.0.1:53212"
  uint64_t sent = 0;      // message data frames handed to the socket
  uint64_t dropped = 0;   // frames dropped from a full queue
  std::size_t queued = 0;
  std::size_t subscriptions = 0;
};

struct ServerStats {
  uint64_t connections = 0;  // accepted since start
  uint64_t refused = 0;      // handshakes refused (no foxglove.websocket.v1)
  uint64_t rejected = 0;     // client messages answered with an error status
  std::vector<ClientStats> clients;  // connected now
};

class Server {
 public:
  // Binds and starts serving; a std::runtime_error naming address and port when it cannot.
  explicit Server(ServerOptions options);
  // Closes every connection and stops the thread.
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  uint16_t port() const;
  // A new channel (its id assigned and returned), advertised to every client now and to
  // each new client on connection.
  uint32_t add_channel(Channel channel);
  // Thread-safe, never blocks on a client.
  void publish(uint32_t channel_id, uint64_t timestamp_ns, const uint8_t* data, std::size_t size);
  ServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vlrr::foxglove
