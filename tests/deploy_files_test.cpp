// The deployment files and docker/: the shipped deployment files load and give every
// host a profile with the lab's addresses; a bad deployment file is an error naming the
// key; docker/compose.yaml parses, has one service per participant plus the discovery
// server, and names only programs, hosts, participants, deployment, profile and scene
// files that exist; docker/Dockerfile builds on Debian 12 with the README's install script.
// Docker itself is not needed: the three-host namespace test is the executed proof.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "participants/cli/deployment.hpp"
#include "participants/lib/px4/motors.hpp"
#include "participants/lib/px4/offboard.hpp"
#include "tests/support/process.hpp"

namespace vlrr {
namespace {

namespace fs = std::filesystem;
std::string src(const std::string& p) { return testing::source_dir() + "/" + p; }

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream b;
  b << in.rdbuf();
  return b.str();
}

TEST(DeployFiles, ShippedDeploymentsLoadAndFillAddresses) {
  for (const char* f : {"deploy/lab.yaml", "deploy/lab_discovery_server.yaml", "deploy/lab_px4.yaml"}) {
    const deploy::Deployment d = deploy::load_deployment(src(f));
    ASSERT_EQ(d.hosts.size(), 3u) << f;
    EXPECT_EQ(d.controller(), "nmpc");
    EXPECT_EQ(d.host_of("perception")->name, "server");
    EXPECT_TRUE(fs::exists(d.scene)) << d.scene;
    const std::string xml = deploy::host_profile(d, d.host("drone"));
    EXPECT_EQ(xml.rfind("<?xml", 0), 0u) << "the declaration stays first:\n" << xml.substr(0, 200);
    if (d.discovery_server) {
      EXPECT_NE(xml.find("<address>" + d.host("server").address + "</address>"), std::string::npos) << xml;
      EXPECT_NE(xml.find("<port>11811</port>"), std::string::npos) << xml;
      EXPECT_EQ(xml.find("127.0.0.1"), std::string::npos) << xml;
    } else {
      for (const auto& h : d.hosts) EXPECT_NE(xml.find("<address>" + h.address + "</address>"), std::string::npos) << xml;
    }
  }
}

TEST(DeployFiles, InterfaceAllowListWritten) {
  const std::string dir = "/tmp/vlrr_deploy_files_" + std::to_string(getpid());
  fs::create_directories(dir);
  std::ofstream(dir + "/d.yaml") << "profile: " << src("qos/lab_unicast.xml")
                                 << "\nhosts:\n  a: {address: 10.1.0.1, interfaces: [10.1.0.1]}\n  b: {address: 10.1.0.2}\n";
  const deploy::Deployment d = deploy::load_deployment(dir + "/d.yaml");
  const std::string a = deploy::host_profile(d, d.host("a")), b = deploy::host_profile(d, d.host("b"));
  EXPECT_NE(a.find("<interfaceWhiteList>"), std::string::npos) << a;
  EXPECT_EQ(b.find("<interfaceWhiteList>"), std::string::npos) << b;
  fs::remove_all(dir);
}

// Each bad file: the error names the key (and the line).
// GIVEN a deployment naming the fast preset (vlrr mission run's default) THEN it loads with
// it (its participants get it as vlrr mission run gives it); an unknown preset is refused naming the key.
TEST(DeployFiles, GivenTheFastPresetThenTheDeploymentLoadsIt) {
  const std::string dir = "/tmp/vlrr_deploy_fast_" + std::to_string(getpid());
  fs::create_directories(dir);
  const std::string path = dir + "/fast.yaml";
  std::ofstream(path) << "profile: " << src("qos/lab_unicast.xml") << "\npreset: fast\nhosts:\n  a: {address: 10.0.0.1}\n";
  EXPECT_EQ(deploy::load_deployment(path).preset, "fast");
  std::ofstream(path) << "profile: " << src("qos/lab_unicast.xml") << "\npreset: quick\nhosts:\n  a: {address: 10.0.0.1}\n";
  try {
    deploy::load_deployment(path);
    ADD_FAILURE() << "preset quick loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("preset"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(DeployFiles, BadDeploymentsNameTheKey) {
  const std::string dir = "/tmp/vlrr_deploy_bad_" + std::to_string(getpid());
  fs::create_directories(dir);
  const std::string prof = "profile: " + src("qos/lab_unicast.xml") + "\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {prof + "hosts:\n  a: {address: 10.0.0.300}\n", "hosts.a.address"},
      {prof + "hosts:\n  a: {address: 10.0.0.1, participants: [nmcp]}\n", "hosts.a.participants[0]"},
      {prof + "hosts:\n  a: {address: 10.0.0.1, participants: [nmpc]}\n  b: {address: 10.0.0.2, participants: [nmpc]}\n",
       "already runs on host a"},
      {prof + "hosts:\n  a: {address: 10.0.0.1, participants: [nmpc]}\n  b: {address: 10.0.0.2, participants: [autopilot]}\n",
       "deploy one controller"},
      {prof + "hosts:\n  a: {address: 10.0.0.1, colour: red}\n", "colour"},
      {prof + "domain: 300\nhosts:\n  a: {address: 10.0.0.1}\n", "domain"},
      {prof, "hosts"},
      {"hosts:\n  a: {address: 10.0.0.1}\n", "profile"},
      {"profile: nowhere.xml\nhosts:\n  a: {address: 10.0.0.1}\n", "no such profile file"},
      {"profile: " + src("qos/discovery_client.xml") + "\nhosts:\n  a: {address: 10.0.0.1}\n", "add discovery_server"},
      {prof + "discovery_server: {host: b}\nhosts:\n  a: {address: 10.0.0.1}\n", "discovery_server.host"},
      {prof + "hosts:\n  a: {address: 10.0.0.1}\n  b: {address: 10.0.0.1}\n", "same address"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string path = dir + "/bad" + std::to_string(i) + ".yaml";
    std::ofstream(path) << cases[i].first;
    try {
      deploy::load_deployment(path);
      ADD_FAILURE() << "accepted:\n" << cases[i].first;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(cases[i].second), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

// "${VAR:-default}" -> default, as compose interpolates with VAR unset.
std::string defaults(const std::string& s) {
  static const std::regex var(R"(\$\{[A-Z_]+:-([^}]*)\})");
  return std::regex_replace(s, var, "$1");
}

// A service with its `<<: *anchor` merge key applied (compose does; yaml-cpp leaves it a key).
YAML::Node merged(const YAML::Node& service) {
  YAML::Node out(YAML::NodeType::Map);
  if (service["<<"].IsMap())
    for (const auto& kv : service["<<"]) out[kv.first.Scalar()] = kv.second;
  for (const auto& kv : service)
    if (kv.first.Scalar() != "<<") out[kv.first.Scalar()] = kv.second;
  return out;
}

TEST(DeployFiles, ComposeNamesOnlyWhatExists) {
  const YAML::Node c = YAML::LoadFile(src("docker/compose.yaml"));
  ASSERT_TRUE(c["services"].IsMap());
  std::set<std::string> services, covered;
  for (const auto& kv : c["services"]) {
    const std::string name = kv.first.Scalar();
    services.insert(name);
    const YAML::Node s = merged(kv.second);
    EXPECT_EQ(s["network_mode"].as<std::string>(""), "host") << name;
    EXPECT_TRUE(s["environment"]["ROS_DOMAIN_ID"].IsDefined()) << name;
    EXPECT_TRUE(s["environment"]["VLRR_QOS"].IsDefined()) << name;
    EXPECT_TRUE(fs::exists(src(defaults(s["environment"]["VLRR_QOS"].as<std::string>())))) << name;
    ASSERT_TRUE(s["command"].IsSequence()) << name;
    std::vector<std::string> argv;
    for (const auto& a : s["command"]) argv.push_back(defaults(a.as<std::string>()));
    ASSERT_FALSE(argv.empty());
    EXPECT_TRUE(fs::exists(testing::bin(argv[0]))) << name << ": no program " << argv[0] << " in build/bin";
    std::map<std::string, std::vector<std::string>> opt;
    for (std::size_t i = 1; i + 1 < argv.size(); ++i)
      if (argv[i].rfind("--", 0) == 0) opt[argv[i]].push_back(argv[i + 1]);
    for (const char* file_opt : {"--deployment", "--profile", "--scene"})
      for (const auto& f : opt[file_opt]) EXPECT_TRUE(fs::exists(src(f))) << name << ": " << file_opt << " " << f;
    ASSERT_EQ(opt["--deployment"].size(), 1u) << name;
    const deploy::Deployment d = deploy::load_deployment(src(opt["--deployment"][0]));
    ASSERT_EQ(opt["--host"].size(), 1u) << name;
    const deploy::Host& h = d.host(opt["--host"][0]);
    for (const auto& only : opt["--only"]) {
      const bool ds = only == "discovery_server" && d.discovery_server && d.discovery_server->host == h.name;
      EXPECT_TRUE(h.runs(only) || ds) << name << ": host " << h.name << " does not run " << only;
      EXPECT_TRUE(covered.insert(only).second) << only << " twice";
      EXPECT_EQ(only, name) << "service named after its participant";
    }
    if (argv.size() > 2 && argv[1] == "mission") {
      EXPECT_EQ(argv[2], "submit") << name;
    }
  }
  // One service per deployed participant, the discovery server, the operator.
  const deploy::Deployment d = deploy::load_deployment(src("deploy/lab_discovery_server.yaml"));
  for (const auto& h : d.hosts)
    for (const auto& p : h.participants) EXPECT_TRUE(covered.count(p)) << "no service runs " << p;
  EXPECT_TRUE(covered.count("discovery_server"));
  EXPECT_TRUE(services.count("operator"));
}

TEST(DeployFiles, DockerfileBuildsLikeTheReadme) {
  const std::string f = slurp(src("docker/Dockerfile"));
  EXPECT_NE(f.find("FROM debian:12"), std::string::npos);
  EXPECT_NE(f.find("bash docker/install-deps.sh"), std::string::npos);
  EXPECT_NE(f.find("-G Ninja"), std::string::npos);
  EXPECT_NE(slurp(src("README.md")).find("bash docker/install-deps.sh"), std::string::npos);
  EXPECT_TRUE(fs::exists(src("docker/install-deps.sh")));
  // The image is the main job's build: no test option (tests/fresh_machine/run.sh --docker
  // builds it with podman and flies scene 1 in it), and no host build tree copied in.
  EXPECT_EQ(f.find("BUILD_TESTING"), std::string::npos);
  EXPECT_EQ(f.find("VLRR_TESTS"), std::string::npos);
  EXPECT_NE(slurp(src(".dockerignore")).find("build"), std::string::npos);
}

// GIVEN the shipped PX4 configs (deploy/px4: an x500-like quad-X) THEN the bridge's rotors
// pass its own check against the model they configure, and every participant that flies the
// model gets the same reversed yaw sign (a model flown with two yaw signs would fight itself).
TEST(DeployFiles, ShippedPx4ConfigsAgreeWithTheModelEverywhere) {
  const std::string bridge_file = src("deploy/px4/px4_bridge.yaml");
  const auto bridge = load_config_file<px4::BridgeParams>(bridge_file, "bridge");
  const auto vehicle = load_config_file<models::VehicleParams>(bridge_file, "vehicle");
  EXPECT_EQ(px4::check_mapping(bridge.actuators, vehicle), "");
  EXPECT_LT(vehicle.k_t_m, 0.0);
  for (const char* f : {"deploy/px4/nmpc.yaml", "deploy/px4/safety_monitor.yaml"})
    EXPECT_DOUBLE_EQ(load_config_file<models::VehicleParams>(src(f), "vehicle").k_t_m, vehicle.k_t_m) << f;
  const deploy::Deployment d = deploy::load_deployment(src("deploy/lab_px4.yaml"));
  EXPECT_EQ(d.host_of("px4_bridge")->name, "drone");
  EXPECT_EQ(d.host_of("simulator"), nullptr);
}

}  // namespace
}  // namespace vlrr
