// A lab deployment file (deploy/lab.yaml): which participant runs on which host, with
// which participant profile, on which DDS domain, through which discovery server.
//
//   domain: 0                          # DDS domain of every host (0..232)
//   profile: ../qos/lab_unicast.xml    # default profile of every host, relative to this file
//   discovery_server: {host: server, port: 11811, id: 0}   # optional: `fastdds discovery` on that host
//   mocap_port: 51001                  # Vicon UDP port (simulator -> mocap_ingest)
//   scene: ../scenes/scene1.yaml       # optional default scene (flags override)
//   preset: paper                      # NMPC preset
//   hosts:
//     drone:  {address: 10.0.0.1, participants: [simulator, mocap_ingest, safety_monitor, nmpc]}
//     server: {address: 10.0.0.2, participants: [perception], profile: ../qos/discovery_client.xml}
//     ground: {address: 10.0.0.3}      # the operator: `vlrr mission submit`
//     # per host also: interfaces: [10.0.0.1]   allow-list of the UDP transports
//
// Invariants after loading: every host has an IPv4 address, each participant runs on at
// most one host, nmpc and autopilot are not both deployed, every profile file exists, a
// profile that names a discovery server (RemoteServer) comes with `discovery_server`.
// Every error is a ConfigError naming the file, key and line.
//
// The profile a host runs with is its profile file with the lab's addresses written in
// (host_profile): initialPeersList = every host's address, RemoteServer = the discovery
// server's address, port and GUID prefix, interfaceWhiteList = the host's `interfaces`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "participants/lib/base/config.hpp"

namespace vlrr::deploy {

struct DiscoveryServer {
  std::string host;  // required: a host of `hosts`
  int port = 11811;
  int id = 0;        // server id: GUID prefix 44.53.<id>.5f.45.50.52.4f.53.49.4d.41
  template <class V>
  void visit(V& v) {
    v("host", host);
    v("port", port, in_range(1, 65535));
    v("id", id, in_range(0, 255));
  }
};

struct Host {
  std::string name;
  std::string address;                    // required, IPv4
  std::vector<std::string> participants;  // simulator, mocap_ingest, safety_monitor, nmpc, autopilot, perception
  std::string profile;                    // absolute after loading (the deployment's default when absent)
  std::vector<std::string> interfaces;    // IPv4 allow-list for the UDP transports (empty: every interface)
  template <class V>
  void visit(V& v) {
    v("address", address);
    v("participants", participants,
      one_of({"simulator", "mocap_ingest", "safety_monitor", "nmpc", "autopilot", "perception", "px4_bridge"}));
    v("profile", profile);
    v("interfaces", interfaces);
  }
  bool runs(const std::string& participant) const;
};

struct Deployment {
  std::string file;
  int domain = 0;
  std::string profile;  // absolute after loading
  std::optional<DiscoveryServer> discovery_server;
  int mocap_port = 51001;
  std::string scene;    // absolute after loading; may be empty
  std::string preset = "paper";
  std::vector<Host> hosts;  // in file order

  template <class V>
  void visit(V& v) {
    v("domain", domain, in_range(0, 232));
    v("profile", profile);
    v("discovery_server", discovery_server);
    v("mocap_port", mocap_port, in_range(1, 65535));
    v("scene", scene);
    v("preset", preset, one_of({"paper", "default", "fast"}));
  }

  // The host of that name; ConfigError listing the hosts when there is none.
  const Host& host(const std::string& name) const;
  // The host a participant runs on, or nullptr.
  const Host* host_of(const std::string& participant) const;
  // The controller deployed (nmpc or autopilot), "" when none.
  std::string controller() const;
};

Deployment load_deployment(const std::string& path);

// The participant profile XML of `host`: its profile file with the lab's addresses in it.
std::string host_profile(const Deployment& d, const Host& host);

}  // namespace vlrr::deploy
