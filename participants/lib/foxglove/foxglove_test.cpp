// The Foxglove WebSocket protocol and server on loopback: the messages' exact shapes, a
// websocketpp client that subscribes and receives, bad input answered and counted (never a
// crash), and a client that stops reading costing only its bounded queue.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "participants/lib/foxglove/client.hpp"
#include "participants/lib/foxglove/protocol.hpp"
#include "participants/lib/foxglove/server.hpp"

namespace vlrr::foxglove {
namespace {

using nlohmann::json;

bool eventually(const std::function<bool()>& pred, double timeout_s = 5.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

// The library's client, keeping every text and binary message it gets.
class Client {
 public:
  explicit Client(uint16_t port, const std::vector<std::string>& subprotocols = {kSubprotocol})
      : client_("127.0.0.1", port, {[this](const std::string& t) { keep(texts_, t); }, [this](const std::string& b) { keep(binaries_, b); }},
                subprotocols) {}
  void send(const std::string& text) { client_.send(text); }
  void send_binary(const std::string& bytes) { client_.send_binary(bytes); }
  bool opened() const { return client_.opened(); }
  bool failed() const { return client_.failed(); }
  std::vector<json> texts() const {
    std::lock_guard<std::mutex> l(mutex_);
    std::vector<json> out;
    for (const auto& t : texts_) out.push_back(json::parse(t));
    return out;
  }
  std::vector<std::string> binaries() const {
    std::lock_guard<std::mutex> l(mutex_);
    return binaries_;
  }
  std::size_t binary_count() const {
    std::lock_guard<std::mutex> l(mutex_);
    return binaries_.size();
  }
  std::string last_binary() const {
    std::lock_guard<std::mutex> l(mutex_);
    return binaries_.empty() ? std::string() : binaries_.back();
  }
  // The first text message with this op after `skip` of them, or null.
  json text_with(const std::string& op, std::size_t skip = 0) const {
    for (const auto& t : texts())
      if (t["op"] == op && skip-- == 0) return t;
    return nullptr;
  }

 private:
  void keep(std::vector<std::string>& into, const std::string& m) {
    std::lock_guard<std::mutex> l(mutex_);
    into.push_back(m);
  }
  mutable std::mutex mutex_;
  std::vector<std::string> texts_, binaries_;
  foxglove::Client client_;  // last: its thread stops before the vectors go
};

// A raw TCP WebSocket client: the handshake by hand, then whatever frames a test wants.
class RawClient {
 public:
  explicit RawClient(uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    // A small receive buffer, so that a client that stops reading is felt soon.
    int small = 4096;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    const std::string req =
        "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
        "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
    write_all(req);
    std::string resp;
    char c;
    while (resp.find("\r\n\r\n") == std::string::npos && ::read(fd_, &c, 1) == 1) resp += c;
    EXPECT_NE(resp.find("101"), std::string::npos) << resp;
  }
  ~RawClient() { close(); }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  // A masked client frame (mask key 0: the payload goes as it is). `declared` overrides the length.
  void frame(uint8_t opcode, const std::string& payload, uint64_t declared = UINT64_MAX, bool whole = true) {
    const uint64_t n = declared == UINT64_MAX ? payload.size() : declared;
    std::string f;
    f += static_cast<char>(0x80 | opcode);
    if (n < 126) {
      f += static_cast<char>(0x80 | n);
    } else if (n < 65536) {
      f += static_cast<char>(0x80 | 126);
      f += static_cast<char>(n >> 8);
      f += static_cast<char>(n & 0xff);
    } else {
      f += static_cast<char>(0x80 | 127);
      for (int i = 7; i >= 0; --i) f += static_cast<char>((n >> (8 * i)) & 0xff);
    }
    f += std::string(4, '\0');
    f += whole ? payload : payload.substr(0, payload.size() / 2);
    write_all(f);
  }
  // Reads until the peer closes (true) or nothing comes for timeout_s (false).
  bool closed_by_peer(double timeout_s) {
    timeval tv{static_cast<time_t>(timeout_s), 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buf[4096];
    for (;;) {
      const ssize_t r = ::read(fd_, buf, sizeof buf);
      if (r == 0) return true;
      if (r < 0) return errno == ECONNRESET;
    }
  }

 private:
  void write_all(const std::string& s) {
    std::size_t off = 0;
    while (off < s.size()) {
      const ssize_t w = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (w <= 0) return;
      off += static_cast<std::size_t>(w);
    }
  }
  int fd_ = -1;
};

ServerOptions any_port() {
  ServerOptions o;
  o.port = 0;
  return o;
}

Channel odom_channel() {
  Channel c;
  c.topic = "/vlrr/odom";
  c.schema_name = "nav_msgs/msg/Odometry";
  c.schema = "std_msgs/Header header\n";
  return c;
}

uint64_t le(const std::string& b, std::size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(b[at + static_cast<std::size_t>(i)])) << (8 * i);
  return v;
}

// GIVEN the protocol's messages THEN their fields are the spec's, and a Message Data frame is
// opcode 1, the subscription id and the timestamp little-endian, then the payload.
TEST(FoxgloveProtocol, GivenServerMessagesThenFieldsAreTheSpecs) {
  const json info = json::parse(server_info_json("vlrr", "42"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "vlrr");
  EXPECT_TRUE(info["capabilities"].is_array() && info["capabilities"].empty());
  EXPECT_EQ(info["sessionId"], "42");
  Channel c = odom_channel();
  c.id = 3;
  const json adv = json::parse(advertise_json({c}));
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 1u);
  EXPECT_EQ(adv["channels"][0]["id"], 3);
  EXPECT_EQ(adv["channels"][0]["topic"], "/vlrr/odom");
  EXPECT_EQ(adv["channels"][0]["encoding"], "cdr");
  EXPECT_EQ(adv["channels"][0]["schemaName"], "nav_msgs/msg/Odometry");
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "ros2msg");
  EXPECT_EQ(json::parse(unadvertise_json({3, 4}))["channelIds"], json::array({3, 4}));
  EXPECT_EQ(json::parse(status_json(StatusLevel::kError, "x"))["level"], 2);
  std::string f;
  const uint8_t payload[3] = {7, 8, 9};
  message_data(0x01020304, 0x1122334455667788ULL, payload, 3, f);
  ASSERT_EQ(f.size(), kMessageDataHeader + 3);
  EXPECT_EQ(f[0], 1);
  EXPECT_EQ(le(f, 1, 4), 0x01020304u);
  EXPECT_EQ(le(f, 5, 8), 0x1122334455667788ULL);
  EXPECT_EQ(f.substr(13), std::string("\x07\x08\x09"));
}

// GIVEN client messages THEN subscribe and unsubscribe parse, other ops are unsupported, and
// what the protocol does not allow is a ProtocolError naming the field.
TEST(FoxgloveProtocol, GivenClientMessagesThenParsedOrRejectedWithTheField) {
  const ClientRequest s = parse_client_message(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":1,"channelId":5}]})");
  EXPECT_EQ(s.kind, ClientRequest::Kind::kSubscribe);
  EXPECT_EQ(s.subscriptions, (std::vector<std::pair<uint32_t, uint32_t>>{{0, 3}, {1, 5}}));
  const ClientRequest u = parse_client_message(R"({"op":"unsubscribe","subscriptionIds":[0,1]})");
  EXPECT_EQ(u.kind, ClientRequest::Kind::kUnsubscribe);
  EXPECT_EQ(u.unsubscriptions, (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(parse_client_message(R"({"op":"setParameters","parameters":[]})").kind, ClientRequest::Kind::kUnsupported);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"{not json", "not JSON"},
      {"[1,2]", "not a JSON object"},
      {R"({"subscriptions":[]})", "no 'op'"},
      {R"({"op":"subscribe"})", "'subscriptions' is not an array"},
      {R"({"op":"subscribe","subscriptions":[7]})", "subscriptions[0] is not an object"},
      {R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":3}]})", "'id' is out of range"},
      {R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":4294967296}]})", "'channelId' is out of range"},
      {R"({"op":"subscribe","subscriptions":[{"id":"a","channelId":3}]})", "'id' is not an integer"},
      {R"({"op":"unsubscribe","subscriptionIds":[1.5]})", "is not an integer"},
  };
  for (const auto& [text, why] : bad) {
    try {
      parse_client_message(text);
      ADD_FAILURE() << text << ": no error";
    } catch (const ProtocolError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << text << ": " << e.what();
    }
  }
}

// GIVEN a server with a channel WHEN a client connects, subscribes and unsubscribes THEN it
// gets serverInfo, the advertise (also of a channel added later), the published messages
// with its subscription id while subscribed, and none after.
TEST(FoxgloveServer, GivenClientWhenSubscribedThenMessagesWithItsSubscriptionId) {
  Server server(any_port());
  ASSERT_GT(server.port(), 0);
  const uint32_t odom = server.add_channel(odom_channel());
  Client client(server.port());
  ASSERT_TRUE(eventually([&] { return !client.text_with("advertise").is_null(); }));
  EXPECT_EQ(client.texts()[0]["op"], "serverInfo");
  EXPECT_EQ(client.text_with("advertise")["channels"][0]["id"], odom);
  Channel later = odom_channel();
  later.topic = "/vlrr/sim/truth";
  const uint32_t truth = server.add_channel(later);
  ASSERT_TRUE(eventually([&] { return !client.text_with("advertise", 1).is_null(); }));
  EXPECT_EQ(client.text_with("advertise", 1)["channels"][0]["topic"], "/vlrr/sim/truth");
  client.send(json{{"op", "subscribe"}, {"subscriptions", {{{"id", 9}, {"channelId", odom}}}}}.dump());
  ASSERT_TRUE(eventually([&] { return server.stats().clients.size() == 1 && server.stats().clients[0].subscriptions == 1; }));
  const std::string payload = "cdr bytes";
  for (int i = 0; i < 5; ++i) {
    server.publish(odom, 1000 + i, reinterpret_cast<const uint8_t*>(payload.data()), payload.size());
    server.publish(truth, 1000 + i, reinterpret_cast<const uint8_t*>(payload.data()), payload.size());  // not subscribed
  }
  ASSERT_TRUE(eventually([&] { return client.binaries().size() == 5; }));
  const auto frames = client.binaries();
  for (int i = 0; i < 5; ++i) {
    const std::string& f = frames[static_cast<std::size_t>(i)];
    EXPECT_EQ(f[0], 1);
    EXPECT_EQ(le(f, 1, 4), 9u);
    EXPECT_EQ(le(f, 5, 8), static_cast<uint64_t>(1000 + i));
    EXPECT_EQ(f.substr(13), payload);
  }
  client.send(R"({"op":"unsubscribe","subscriptionIds":[9]})");
  ASSERT_TRUE(eventually([&] { return server.stats().clients[0].subscriptions == 0; }));
  server.publish(odom, 2000, reinterpret_cast<const uint8_t*>(payload.data()), payload.size());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(client.binaries().size(), 5u);
  EXPECT_EQ(server.stats().rejected, 0u);
}

// GIVEN bad input THEN each is answered with an error status naming it and counted, the
// connection goes on; a client without the subprotocol is refused at the handshake; an
// oversized frame closes only that connection; a client gone mid-frame leaves the server
// serving the others.
TEST(FoxgloveServer, GivenBadInputThenRejectedNamedAndServingGoesOn) {
  ServerOptions o = any_port();
  o.max_incoming_bytes = 1024;
  Server server(o);
  const uint32_t odom = server.add_channel(odom_channel());
  Client client(server.port());
  ASSERT_TRUE(eventually([&] { return client.opened() && !client.text_with("advertise").is_null(); }));
  client.send("{not json");
  client.send(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})");
  client.send(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":1,"channelId":1}]})");
  client.send(R"({"op":"unsubscribe","subscriptionIds":[42]})");
  client.send(R"({"op":"getParameters","parameterNames":[]})");
  client.send_binary(std::string("\x01\x01\x00\x00\x00payload", 10));
  ASSERT_TRUE(eventually([&] { return server.stats().rejected == 6; })) << server.stats().rejected;
  std::vector<std::string> messages;
  for (const auto& t : client.texts())
    if (t["op"] == "status") {
      EXPECT_EQ(t["level"], 2);
      messages.push_back(t["message"]);
    }
  ASSERT_EQ(messages.size(), 6u);
  EXPECT_NE(messages[0].find("not JSON"), std::string::npos) << messages[0];
  EXPECT_NE(messages[1].find("no channel 99"), std::string::npos) << messages[1];
  EXPECT_NE(messages[2].find("subscription id 1 is in use"), std::string::npos) << messages[2];
  EXPECT_NE(messages[3].find("no subscription 42"), std::string::npos) << messages[3];
  EXPECT_NE(messages[4].find("getParameters"), std::string::npos) << messages[4];
  EXPECT_NE(messages[5].find("binary"), std::string::npos) << messages[5];
  EXPECT_EQ(server.stats().clients.at(0).subscriptions, 1u);  // the valid half of the third message
  {
    Client stranger(server.port(), {"some.other.protocol"});
    ASSERT_TRUE(eventually([&] { return stranger.failed(); }));
  }
  EXPECT_EQ(server.stats().refused, 1u);
  {
    RawClient big(server.port());
    big.frame(0x1, std::string(4096, 'x'));
    EXPECT_TRUE(big.closed_by_peer(5.0)) << "an oversized frame did not close the connection";
  }
  {
    RawClient gone(server.port());
    gone.frame(0x1, std::string(200, 'y'), UINT64_MAX, false);  // half a frame, then gone
  }
  const std::string payload = "still serving";
  ASSERT_TRUE(eventually([&] {
    server.publish(odom, 7, reinterpret_cast<const uint8_t*>(payload.data()), payload.size());
    return client.binary_count() > 0;
  }));
  EXPECT_EQ(client.last_binary().substr(13), payload);
  EXPECT_TRUE(eventually([&] { return server.stats().clients.size() == 1; }));
}

// GIVEN a client that subscribes and then stops reading WHEN far more is published than its
// socket and queue hold THEN its queue stays within max_queue_messages, the oldest frames are
// dropped and counted, and a second client still gets every message.
TEST(FoxgloveServer, GivenClientThatStopsReadingThenBoundedQueueOldestDroppedOthersServed) {
  ServerOptions o = any_port();
  o.max_queue_messages = 1000;
  o.max_socket_buffer_bytes = 64 * 1024;
  Server server(o);
  const uint32_t odom = server.add_channel(odom_channel());
  RawClient stuck(server.port());
  stuck.frame(0x1, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  Client good(server.port());
  ASSERT_TRUE(eventually([&] { return good.opened(); }));
  good.send(R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":1}]})");
  ASSERT_TRUE(eventually([&] {
    const auto s = server.stats();
    return s.clients.size() == 2 && s.clients[0].subscriptions == 1 && s.clients[1].subscriptions == 1;
  }));
  const std::string payload(1000, 'p');
  const int n = 20000;  // 20 MB: far beyond the stuck client's queue and the loopback socket buffers (~4 MB)
  for (int i = 0; i < n; ++i) {
    server.publish(odom, static_cast<uint64_t>(i), reinterpret_cast<const uint8_t*>(payload.data()), payload.size());
    // Paced by the good client (never 500 behind), so only the stuck one can overflow.
    ASSERT_TRUE(eventually([&] { return good.binary_count() + 500 > static_cast<std::size_t>(i); }, 20.0));
  }
  ASSERT_TRUE(eventually([&] { return good.binary_count() == static_cast<std::size_t>(n); }, 20.0)) << good.binary_count();
  const auto s = server.stats();
  uint64_t dropped = 0;
  for (const auto& c : s.clients) {
    EXPECT_LE(c.queued, o.max_queue_messages);
    dropped += c.dropped;
  }
  EXPECT_GT(dropped, static_cast<uint64_t>(n / 2));
  EXPECT_EQ(le(good.last_binary(), 5, 8), static_cast<uint64_t>(n - 1));
}

}  // namespace
}  // namespace vlrr::foxglove
