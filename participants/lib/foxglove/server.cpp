#include "participants/lib/foxglove/server.hpp"

#ifndef ASIO_STANDALONE
#define ASIO_STANDALONE
#endif
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace vlrr::foxglove {

namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

struct Client {
  std::string remote;
  std::map<uint32_t, uint32_t> channel_of;   // subscription id -> channel id
  std::map<uint32_t, uint32_t> sub_of;       // channel id -> subscription id
  std::deque<std::string> queue;             // Message Data frames not yet handed to the socket
  std::size_t queued_bytes = 0;
  uint64_t sent = 0, dropped = 0;
};

}  // namespace

struct Server::Impl {
  explicit Impl(ServerOptions o) : options(std::move(o)), retry(ws_io()) {}

  asio::io_service& ws_io() {
    ws.init_asio();
    return ws.get_io_service();
  }

  ServerOptions options;
  WsServer ws;
  asio::steady_timer retry;
  std::thread thread;
  std::mutex stop_mutex;
  std::condition_variable stopped_cv;
  bool stopped = false;

  mutable std::mutex mutex;  // guards everything below
  std::map<Hdl, Client, std::owner_less<Hdl>> clients;
  std::vector<Channel> channels;
  uint64_t connections = 0, refused = 0, rejected = 0;
  std::string session_id;
  uint16_t port = 0;
  std::atomic<bool> drain_posted{false};
  bool retry_pending = false;  // io thread only

  // Text to one client (io thread).
  void send_text(Hdl h, const std::string& text) {
    websocketpp::lib::error_code ec;
    ws.send(h, text, websocketpp::frame::opcode::text, ec);
  }

  void reject(Hdl h, const std::string& why) {
    {
      std::lock_guard<std::mutex> l(mutex);
      ++rejected;
    }
    send_text(h, status_json(StatusLevel::kError, why));
  }

  void on_open(Hdl h) {
    std::string remote;
    websocketpp::lib::error_code ec;
    if (auto con = ws.get_con_from_hdl(h, ec)) remote = con->get_remote_endpoint();
    std::string advertise;
    {
      std::lock_guard<std::mutex> l(mutex);
      clients[h].remote = remote;
      ++connections;
      advertise = advertise_json(channels);
    }
    send_text(h, server_info_json(options.name, session_id));
    send_text(h, advertise);  // always one on connection, even with no channel yet
  }

  void on_close(Hdl h) {
    std::lock_guard<std::mutex> l(mutex);
    clients.erase(h);
  }

  void on_text(Hdl h, const std::string& text) {
    ClientRequest r;
    try {
      r = parse_client_message(text);
    } catch (const ProtocolError& e) {
      reject(h, std::string("bad client message: ") + e.what());
      return;
    }
    std::vector<std::string> errors;
    {
      std::lock_guard<std::mutex> l(mutex);
      auto it = clients.find(h);
      if (it == clients.end()) return;
      Client& c = it->second;
      if (r.kind == ClientRequest::Kind::kSubscribe) {
        for (const auto& [sub, channel] : r.subscriptions) {
          if (channel == 0 || channel > channels.size()) {
            errors.push_back("subscribe: no channel " + std::to_string(channel));
          } else if (c.channel_of.count(sub)) {
            errors.push_back("subscribe: subscription id " + std::to_string(sub) + " is in use");
          } else if (c.sub_of.count(channel)) {
            errors.push_back("subscribe: channel " + std::to_string(channel) + " is already subscribed");
          } else {
            c.channel_of[sub] = channel;
            c.sub_of[channel] = sub;
          }
        }
      } else if (r.kind == ClientRequest::Kind::kUnsubscribe) {
        for (const uint32_t sub : r.unsubscriptions) {
          auto s = c.channel_of.find(sub);
          if (s == c.channel_of.end()) {
            errors.push_back("unsubscribe: no subscription " + std::to_string(sub));
            continue;
          }
          c.sub_of.erase(s->second);
          c.channel_of.erase(s);
        }
      } else {
        errors.push_back("op '" + r.op + "' is not offered by this server (no capabilities)");
      }
    }
    for (const auto& e : errors) reject(h, e);
  }

  // Hands queued frames to the sockets while their buffers have room (io thread).
  void drain() {
    drain_posted = false;
    bool backlog = false;
    {
      std::lock_guard<std::mutex> l(mutex);
      for (auto& [h, c] : clients) {
        websocketpp::lib::error_code ec;
        auto con = ws.get_con_from_hdl(h, ec);
        if (ec || !con) continue;
        while (!c.queue.empty() && con->get_buffered_amount() < options.max_socket_buffer_bytes) {
          const std::string& frame = c.queue.front();
          if (con->send(frame.data(), frame.size(), websocketpp::frame::opcode::binary)) break;  // closing
          c.queued_bytes -= frame.size();
          c.queue.pop_front();
          ++c.sent;
        }
        if (!c.queue.empty()) backlog = true;
      }
    }
    if (backlog && !retry_pending) {
      retry_pending = true;
      retry.expires_after(std::chrono::milliseconds(5));
      retry.async_wait([this](const asio::error_code& ec) {
        retry_pending = false;
        if (!ec) drain();
      });
    }
  }
};

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  Impl& m = *impl_;
  m.session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
  m.ws.clear_access_channels(websocketpp::log::alevel::all);
  m.ws.clear_error_channels(websocketpp::log::elevel::all);
  m.ws.set_reuse_addr(true);
  // Nagle off: a Message Data frame is small and must leave now, not wait for the ACK of the
  // previous one (with Nagle, two clients saw odometry p99 25 ms on loopback; without, ~1 ms).
  m.ws.set_socket_init_handler([](Hdl, asio::ip::tcp::socket& s) {
    asio::error_code ec;
    s.set_option(asio::ip::tcp::no_delay(true), ec);
  });
  m.ws.set_max_message_size(m.options.max_incoming_bytes);
  m.ws.set_validate_handler([&m](Hdl h) {
    websocketpp::lib::error_code ec;
    auto con = m.ws.get_con_from_hdl(h, ec);
    if (ec || !con) return false;
    for (const auto& p : con->get_requested_subprotocols())
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol, ec);
        return !ec;
      }
    std::lock_guard<std::mutex> l(m.mutex);
    ++m.refused;
    return false;
  });
  m.ws.set_open_handler([&m](Hdl h) { m.on_open(h); });
  m.ws.set_close_handler([&m](Hdl h) { m.on_close(h); });
  m.ws.set_fail_handler([&m](Hdl h) { m.on_close(h); });
  m.ws.set_message_handler([&m](Hdl h, WsServer::message_ptr msg) {
    if (msg->get_opcode() == websocketpp::frame::opcode::text) {
      m.on_text(h, msg->get_payload());
    } else {
      m.reject(h, "binary client messages are not accepted (this server offers no clientPublish)");
    }
  });
  const std::string where = m.options.address + ":" + std::to_string(m.options.port);
  asio::error_code aec;
  const asio::ip::address address = asio::ip::make_address(m.options.address, aec);
  if (aec) throw std::runtime_error("foxglove bridge: address '" + m.options.address + "': " + aec.message());
  websocketpp::lib::error_code ec;
  m.ws.listen(asio::ip::tcp::endpoint(address, m.options.port), ec);
  if (ec) throw std::runtime_error("foxglove bridge: cannot listen on " + where + ": " + ec.message());
  m.ws.start_accept(ec);
  if (ec) throw std::runtime_error("foxglove bridge: cannot accept on " + where + ": " + ec.message());
  m.port = m.ws.get_local_endpoint(aec).port();
  m.thread = std::thread([&m] {
    try {
      m.ws.run();
    } catch (const std::exception&) {
      // A handler that threw ends the serving thread; the bridge stops serving, the stack goes on.
    }
    std::lock_guard<std::mutex> l(m.stop_mutex);
    m.stopped = true;
    m.stopped_cv.notify_all();
  });
}

Server::~Server() {
  Impl& m = *impl_;
  asio::post(m.ws.get_io_service(), [&m] {
    websocketpp::lib::error_code ec;
    m.ws.stop_listening(ec);
    m.retry.cancel();
    std::vector<Hdl> hs;
    {
      std::lock_guard<std::mutex> l(m.mutex);
      for (const auto& [h, c] : m.clients) hs.push_back(h);
    }
    for (const auto& h : hs) m.ws.close(h, websocketpp::close::status::going_away, "bridge stopping", ec);
  });
  {
    // A client that does not answer the close handshake does not hold the stop up.
    std::unique_lock<std::mutex> l(m.stop_mutex);
    if (!m.stopped_cv.wait_for(l, std::chrono::seconds(1), [&m] { return m.stopped; })) m.ws.stop();
  }
  if (m.thread.joinable()) m.thread.join();
}

uint16_t Server::port() const { return impl_->port; }

uint32_t Server::add_channel(Channel channel) {
  Impl& m = *impl_;
  std::string text;
  std::vector<Hdl> hs;
  {
    std::lock_guard<std::mutex> l(m.mutex);
    channel.id = static_cast<uint32_t>(m.channels.size() + 1);
    m.channels.push_back(channel);
    text = advertise_json({channel});
    for (const auto& [h, c] : m.clients) hs.push_back(h);
  }
  asio::post(m.ws.get_io_service(), [&m, text, hs] {
    for (const auto& h : hs) m.send_text(h, text);
  });
  return channel.id;
}

void Server::publish(uint32_t channel_id, uint64_t timestamp_ns, const uint8_t* data, std::size_t size) {
  Impl& m = *impl_;
  bool queued = false;
  {
    std::lock_guard<std::mutex> l(m.mutex);
    for (auto& [h, c] : m.clients) {
      const auto s = c.sub_of.find(channel_id);
      if (s == c.sub_of.end()) continue;
      std::string frame;
      message_data(s->second, timestamp_ns, data, size, frame);
      c.queued_bytes += frame.size();
      c.queue.push_back(std::move(frame));
      while (!c.queue.empty() &&
             (c.queue.size() > m.options.max_queue_messages || c.queued_bytes > m.options.max_queue_bytes)) {
        c.queued_bytes -= c.queue.front().size();
        c.queue.pop_front();
        ++c.dropped;
      }
      queued = true;
    }
  }
  if (queued && !m.drain_posted.exchange(true)) asio::post(m.ws.get_io_service(), [&m] { m.drain(); });
}

ServerStats Server::stats() const {
  const Impl& m = *impl_;
  std::lock_guard<std::mutex> l(m.mutex);
  ServerStats s;
  s.connections = m.connections;
  s.refused = m.refused;
  s.rejected = m.rejected;
  for (const auto& [h, c] : m.clients)
    s.clients.push_back({c.remote, c.sent, c.dropped, c.queue.size(), c.channel_of.size()});
  return s;
}

}  // namespace vlrr::foxglove
