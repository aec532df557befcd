// vlrr-foxglove-bridge: every topic on the bus, live, for Foxglove and Lichtblick (see node.hpp).
#include "participants/foxglove_bridge/node.hpp"

int main(int argc, char** argv) {
  return vlrr::run_participant<vlrr::foxglove::BridgeConfig, vlrr::foxglove::BridgeNode>(
      argc, argv, "foxglove_bridge",
      "VLRR Foxglove bridge: every topic on the bus over the Foxglove WebSocket protocol (ws://localhost:8765)");
}
