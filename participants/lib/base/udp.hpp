// UDP datagrams for the motion-capture stream (the simulator sends what a Vicon system
// sends; the ingest receives it). Plain POSIX sockets, IPv4, unicast or multicast. No DDS.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vlrr::net {

class UdpSender {
 public:
  // Throws std::runtime_error naming the address when the socket cannot be set up.
  UdpSender(const std::string& address, uint16_t port);
  ~UdpSender();
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;
  // False when the kernel refused the datagram (never throws).
  bool send(const uint8_t* data, std::size_t size);
  bool send(const std::vector<uint8_t>& d) { return send(d.data(), d.size()); }

 private:
  int fd_ = -1;
  std::vector<uint8_t> addr_;  // sockaddr_in
};

class UdpReceiver {
 public:
  // Binds address:port (address "0.0.0.0" for any); joins `multicast_group` when not empty.
  // Throws std::runtime_error naming address and port when the socket cannot be set up.
  UdpReceiver(const std::string& bind_address, uint16_t port, const std::string& multicast_group = {});
  ~UdpReceiver();
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;
  // Waits up to timeout_s for one datagram into buf (resized to what arrived); false on
  // timeout or error. Datagrams longer than max_size are truncated (and reported too long
  // through `truncated`).
  bool receive(std::vector<uint8_t>& buf, double timeout_s, std::size_t max_size = 65536, bool* truncated = nullptr);
  uint16_t port() const { return port_; }

 private:
  int fd_ = -1;
  uint16_t port_ = 0;
};

}  // namespace vlrr::net
