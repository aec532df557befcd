#include "participants/lib/foxglove/client.hpp"

#ifndef ASIO_STANDALONE
#define ASIO_STANDALONE
#endif
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace vlrr::foxglove {

using WsClient = websocketpp::client<websocketpp::config::asio_client>;

struct Client::Impl {
  WsClient ws;
  websocketpp::connection_hdl hdl;
  std::thread thread;
  Callbacks callbacks;
  mutable std::mutex mutex;
  bool opened = false, failed = false, closed = false;

  void set(bool& flag) {
    std::lock_guard<std::mutex> l(mutex);
    flag = true;
  }
  bool get(const bool& flag) const {
    std::lock_guard<std::mutex> l(mutex);
    return flag;
  }
};

Client::Client(const std::string& host, uint16_t port, Callbacks callbacks, const std::vector<std::string>& subprotocols)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.callbacks = std::move(callbacks);
  m.ws.clear_access_channels(websocketpp::log::alevel::all);
  m.ws.clear_error_channels(websocketpp::log::elevel::all);
  m.ws.init_asio();
  m.ws.set_socket_init_handler([](websocketpp::connection_hdl, asio::ip::tcp::socket& s) {
    asio::error_code ec;
    s.set_option(asio::ip::tcp::no_delay(true), ec);  // as Foxglove's clients do
  });
  m.ws.set_open_handler([&m](websocketpp::connection_hdl) { m.set(m.opened); });
  m.ws.set_fail_handler([&m](websocketpp::connection_hdl) { m.set(m.failed); });
  m.ws.set_close_handler([&m](websocketpp::connection_hdl) { m.set(m.closed); });
  m.ws.set_message_handler([&m](websocketpp::connection_hdl, WsClient::message_ptr msg) {
    const auto& f = msg->get_opcode() == websocketpp::frame::opcode::text ? m.callbacks.text : m.callbacks.binary;
    if (f) f(msg->get_payload());
  });
  websocketpp::lib::error_code ec;
  auto con = m.ws.get_connection("ws://" + host + ":" + std::to_string(port), ec);
  if (ec) throw std::runtime_error("foxglove client: ws://" + host + ":" + std::to_string(port) + ": " + ec.message());
  for (const auto& p : subprotocols) con->add_subprotocol(p, ec);
  m.hdl = con->get_handle();
  m.ws.connect(con);
  m.thread = std::thread([&m] { m.ws.run(); });
}

Client::~Client() {
  Impl& m = *impl_;
  websocketpp::lib::error_code ec;
  if (m.get(m.opened) && !m.get(m.closed)) m.ws.close(m.hdl, websocketpp::close::status::normal, "", ec);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!m.get(m.closed) && !m.get(m.failed) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  m.ws.stop();
  if (m.thread.joinable()) m.thread.join();
}

bool Client::opened() const { return impl_->get(impl_->opened); }
bool Client::failed() const { return impl_->get(impl_->failed); }
bool Client::closed() const { return impl_->get(impl_->closed); }

void Client::send(const std::string& text) {
  websocketpp::lib::error_code ec;
  impl_->ws.send(impl_->hdl, text, websocketpp::frame::opcode::text, ec);
}

void Client::send_binary(const std::string& bytes) {
  websocketpp::lib::error_code ec;
  impl_->ws.send(impl_->hdl, bytes, websocketpp::frame::opcode::binary, ec);
}

}  // namespace vlrr::foxglove
