// A minimal Foxglove WebSocket client on websocketpp (its own thread), for the bridge's
// benchmark and tests: connects with the subprotocols given, hands each text and binary
// message to a callback on its thread, sends text and binary frames. Not a viewer: Foxglove
// itself, or @foxglove/ws-protocol, is what users connect with.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "participants/lib/foxglove/protocol.hpp"

namespace vlrr::foxglove {

class Client {
 public:
  struct Callbacks {
    std::function<void(const std::string&)> text;    // JSON from the server
    std::function<void(const std::string&)> binary;  // Message Data and other binary frames
  };
  // Connects to ws://host:port (asynchronously: see opened(), failed()).
  Client(const std::string& host, uint16_t port, Callbacks callbacks,
         const std::vector<std::string>& subprotocols = {kSubprotocol});
  // Closes (normal closure), waits up to 2 s for the close, stops the thread.
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  bool opened() const;
  bool failed() const;
  bool closed() const;
  void send(const std::string& text);
  void send_binary(const std::string& bytes);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vlrr::foxglove
