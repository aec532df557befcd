#include "participants/lib/foxglove/protocol.hpp"

#include <nlohmann/json.hpp>

#include <limits>

namespace vlrr::foxglove {

namespace {

using nlohmann::json;

uint32_t uint32_field(const json& o, const char* key, const std::string& where) {
  const auto it = o.find(key);
  if (it == o.end()) throw ProtocolError(where + ": no '" + key + "'");
  if (!it->is_number_integer() && !it->is_number_unsigned())
    throw ProtocolError(where + ": '" + key + "' is not an integer");
  if (it->is_number_unsigned()) {
    const auto v = it->get<uint64_t>();
    if (v > std::numeric_limits<uint32_t>::max()) throw ProtocolError(where + ": '" + key + "' is out of range");
    return static_cast<uint32_t>(v);
  }
  const auto v = it->get<int64_t>();
  if (v < 0 || v > std::numeric_limits<uint32_t>::max()) throw ProtocolError(where + ": '" + key + "' is out of range");
  return static_cast<uint32_t>(v);
}

const json& array_field(const json& o, const char* key, const std::string& op) {
  const auto it = o.find(key);
  if (it == o.end() || !it->is_array()) throw ProtocolError(op + ": '" + key + "' is not an array");
  return *it;
}

}  // namespace

std::string server_info_json(const std::string& name, const std::string& session_id) {
  return json{{"op", "serverInfo"},
              {"name", name},
              {"capabilities", json::array()},
              {"supportedEncodings", json::array()},
              {"metadata", json::object()},
              {"sessionId", session_id}}
      .dump();
}

std::string status_json(StatusLevel level, const std::string& message) {
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump();
}

std::string advertise_json(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string unadvertise_json(const std::vector<uint32_t>& channel_ids) {
  return json{{"op", "unadvertise"}, {"channelIds", channel_ids}}.dump();
}

void message_data(uint32_t subscription_id, uint64_t timestamp_ns, const uint8_t* payload, std::size_t size,
                  std::string& frame) {
  frame.resize(kMessageDataHeader + size);
  frame[0] = 0x01;
  for (int i = 0; i < 4; ++i) frame[static_cast<std::size_t>(1 + i)] = static_cast<char>(subscription_id >> (8 * i));
  for (int i = 0; i < 8; ++i) frame[static_cast<std::size_t>(5 + i)] = static_cast<char>(timestamp_ns >> (8 * i));
  if (size > 0) frame.replace(kMessageDataHeader, size, reinterpret_cast<const char*>(payload), size);
}

ClientRequest parse_client_message(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw ProtocolError("not JSON");
  if (!j.is_object()) throw ProtocolError("not a JSON object");
  const auto op_it = j.find("op");
  if (op_it == j.end() || !op_it->is_string()) throw ProtocolError("no 'op' string");
  ClientRequest r;
  r.op = op_it->get<std::string>();
  if (r.op == "subscribe") {
    r.kind = ClientRequest::Kind::kSubscribe;
    const json& subs = array_field(j, "subscriptions", r.op);
    for (std::size_t i = 0; i < subs.size(); ++i) {
      const std::string where = "subscribe: subscriptions[" + std::to_string(i) + "]";
      if (!subs[i].is_object()) throw ProtocolError(where + " is not an object");
      r.subscriptions.emplace_back(uint32_field(subs[i], "id", where), uint32_field(subs[i], "channelId", where));
    }
  } else if (r.op == "unsubscribe") {
    r.kind = ClientRequest::Kind::kUnsubscribe;
    const json& ids = array_field(j, "subscriptionIds", r.op);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      json wrap{{"id", ids[i]}};
      r.unsubscriptions.push_back(uint32_field(wrap, "id", "unsubscribe: subscriptionIds[" + std::to_string(i) + "]"));
    }
  } else {
    r.kind = ClientRequest::Kind::kUnsupported;
  }
  return r;
}

}  // namespace vlrr::foxglove
