// The Foxglove WebSocket protocol, subprotocol `foxglove.websocket.v1`
// (https://github.com/foxglove/ws-protocol, docs/spec.md), as a server speaks it, without any
// socket: the JSON the server sends (serverInfo, status, advertise, unadvertise), the binary
// Message Data frame, and the parsing of what a client sends (subscribe, unsubscribe). This
// bridge offers no optional capability: clients cannot publish, call services or set
// parameters, so it cannot command the vehicle.
//
// A client message that is not what the protocol allows is a ProtocolError naming what was
// wrong (not JSON, no op, a field of the wrong type, a value out of range); the server answers
// it with a status message and goes on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace vlrr::foxglove {

constexpr const char* kSubprotocol = "foxglove.websocket.v1";

class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Channel {
  uint32_t id = 0;
  std::string topic;                       // "/vlrr/odom"
  std::string encoding = "cdr";            // message encoding
  std::string schema_name;                 // "nav_msgs/msg/Odometry"
  std::string schema;                      // the full ros2msg definition
  std::string schema_encoding = "ros2msg";
};

enum class StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };

std::string server_info_json(const std::string& name, const std::string& session_id);
std::string status_json(StatusLevel level, const std::string& message);
std::string advertise_json(const std::vector<Channel>& channels);
std::string unadvertise_json(const std::vector<uint32_t>& channel_ids);

// Message Data: opcode 0x01, subscription id (uint32 LE), receive time [ns] (uint64 LE), payload.
constexpr std::size_t kMessageDataHeader = 1 + 4 + 8;
void message_data(uint32_t subscription_id, uint64_t timestamp_ns, const uint8_t* payload, std::size_t size,
                  std::string& frame);

struct ClientRequest {
  enum class Kind { kSubscribe, kUnsubscribe, kUnsupported };
  Kind kind = Kind::kUnsupported;
  std::vector<std::pair<uint32_t, uint32_t>> subscriptions;  // (subscription id, channel id)
  std::vector<uint32_t> unsubscriptions;                      // subscription ids
  std::string op;                                             // as the client named it
};

// A client's text message. ProtocolError when it is not one the protocol defines in a valid
// form; an op the protocol defines but this server does not offer is kUnsupported.
ClientRequest parse_client_message(const std::string& text);

}  // namespace vlrr::foxglove
