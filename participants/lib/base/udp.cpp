#include "participants/lib/base/udp.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace vlrr::net {

namespace {
sockaddr_in make_addr(const std::string& address, uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1)
    throw std::runtime_error("'" + address + "' is not an IPv4 address");
  return a;
}
std::string where(const std::string& address, uint16_t port) { return address + ":" + std::to_string(port); }
}  // namespace

UdpSender::UdpSender(const std::string& address, uint16_t port) {
  const sockaddr_in a = make_addr(address, port);
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error("UDP socket for " + where(address, port) + ": " + std::strerror(errno));
  if (IN_MULTICAST(ntohl(a.sin_addr.s_addr))) {
    const unsigned char ttl = 1;  // stay on the local network
    setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
  }
  addr_.resize(sizeof a);
  std::memcpy(addr_.data(), &a, sizeof a);
}

UdpSender::~UdpSender() {
  if (fd_ >= 0) close(fd_);
}

bool UdpSender::send(const uint8_t* data, std::size_t size) {
  const ssize_t n = sendto(fd_, data, size, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(addr_.data()),
                           static_cast<socklen_t>(addr_.size()));
  return n == static_cast<ssize_t>(size);
}

UdpReceiver::UdpReceiver(const std::string& bind_address, uint16_t port, const std::string& multicast_group) {
  const sockaddr_in a = make_addr(bind_address, port);
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error("UDP socket for " + where(bind_address, port) + ": " + std::strerror(errno));
  const int one = 1;
  setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const std::string e = std::strerror(errno);
    close(fd_);
    throw std::runtime_error("cannot bind UDP " + where(bind_address, port) + ": " + e);
  }
  if (!multicast_group.empty()) {
    ip_mreq m{};
    if (inet_pton(AF_INET, multicast_group.c_str(), &m.imr_multiaddr) != 1) {
      close(fd_);
      throw std::runtime_error("'" + multicast_group + "' is not an IPv4 multicast group");
    }
    m.imr_interface.s_addr = a.sin_addr.s_addr;
    if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &m, sizeof m) != 0) {
      const std::string e = std::strerror(errno);
      close(fd_);
      throw std::runtime_error("cannot join multicast group " + multicast_group + ": " + e);
    }
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  port_ = ntohs(bound.sin_port);
}

UdpReceiver::~UdpReceiver() {
  if (fd_ >= 0) close(fd_);
}

bool UdpReceiver::receive(std::vector<uint8_t>& buf, double timeout_s, std::size_t max_size, bool* truncated) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_s <= 0 ? 0 : static_cast<int>(timeout_s * 1000.0 + 0.5);
  if (poll(&p, 1, ms) <= 0) return false;
  buf.resize(max_size);
  const ssize_t n = recv(fd_, buf.data(), buf.size(), MSG_TRUNC);
  if (n < 0) return false;
  if (truncated) *truncated = static_cast<std::size_t>(n) > max_size;
  buf.resize(std::min(static_cast<std::size_t>(n), max_size));
  return true;
}

}  // namespace vlrr::net
