// DDS-Security over real processes and sockets: a keystore made by `vlrr security`, secure
// participants exchanging data, and the attacks the lab must withstand: no credentials,
// valid credentials without the permission, a tampered permissions document, credentials
// from another keystore. Writers run as `vlrr topic pub` child processes; readers here.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "participants/lib/base/config.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/dds/security.hpp"
#include "participants/lib/base/topics.hpp"
#include "tests/support/process.hpp"
#include "tests/support/dds_options.hpp"
#include "vlrr_msgs/msg/MotorCommandPubSubTypes.h"
#include "vlrr_msgs/msg/OperatorCommandPubSubTypes.h"

namespace vlrr {
namespace {

namespace fs = std::filesystem;
using testing::Process;
using Command = vlrr_msgs::msg::dds_::MotorCommand_;
using CommandPST = vlrr_msgs::msg::dds_::MotorCommand_PubSubType;

using testing::local_qos;
std::string domain() { return std::to_string(testing::test_domain()); }

fs::path base_dir() { return fs::temp_directory_path() / ("vlrr_security_test_" + std::to_string(getpid())); }

dds::QosOptions secure(const std::string& keystore, const std::string& enclave) {
  dds::QosOptions q = testing::local_qos_options();
  q.keystore = keystore;
  q.enclave = enclave;
  return q;
}

// `vlrr security ...` as a child; its exit code.
int vlrr_security(const std::vector<std::string>& args, std::string* err = nullptr) {
  std::vector<std::string> argv = {"vlrr", "security"};
  argv.insert(argv.end(), args.begin(), args.end());
  Process p(argv);
  EXPECT_TRUE(p.wait(60.0));
  if (err) *err = p.err();
  return p.exit_code();
}

// A `vlrr topic pub` of approved commands from `source`, 50 Hz, with the given keystore
// and enclave (empty keystore: no security).
std::unique_ptr<Process> approved_publisher(const std::string& keystore, const std::string& enclave,
                                            const std::string& source) {
  std::vector<std::string> argv = {"vlrr", "topic", "pub", topics::control_approved().ros_name,
                                   "{source: " + source + ", force_newton: [1.0, 1.0, 1.0, 1.0]}", "-r", "50",
                                   "--qos", local_qos(), "--domain", domain()};
  if (!keystore.empty()) argv.insert(argv.end(), {"--keystore", keystore, "--enclave", enclave});
  return std::make_unique<Process>(argv, std::map<std::string, std::string>{{"VLRR_QOS_DIR",
                                                                              testing::source_dir() + "/qos"}});
}

// Approved commands received, by source.
struct CommandLog {
  std::mutex m;
  std::multiset<std::string> sources;
  size_t count(const std::string& s) {
    std::lock_guard<std::mutex> l(m);
    return sources.count(s);
  }
  size_t total() {
    std::lock_guard<std::mutex> l(m);
    return sources.size();
  }
};

dds::Reader<Command>& listen(dds::Participant& p, CommandLog& log) {
  return p.reader<CommandPST>(topics::control_approved(), [&log](const Command& c, const dds::SampleMeta&) {
    std::lock_guard<std::mutex> l(log.m);
    log.sources.insert(c.source());
  });
}

class SecurityTest : public ::testing::Test {
 protected:
  // One keystore with every stack enclave, and a foreign one (another lab's).
  static void SetUpTestSuite() {
    fs::remove_all(base_dir());
    fs::create_directories(base_dir());
    ASSERT_EQ(vlrr_security({"create-keystore", ks(), "--all"}), 0);
    ASSERT_EQ(vlrr_security({"create-keystore", foreign()}), 0);
    ASSERT_EQ(vlrr_security({"add-enclave", foreign(), "safety_monitor", "simulator"}), 0);
  }
  static void TearDownTestSuite() { fs::remove_all(base_dir()); }
  static std::string ks() { return (base_dir() / "ks").string(); }
  static std::string foreign() { return (base_dir() / "foreign").string(); }
};

// GIVEN the CLI THEN the keystore has every stack enclave, each checks clean, and bad
// input (existing keystore, unknown enclave, unwritable place) exits 2 naming it.
TEST_F(SecurityTest, GivenCliThenKeystoreHasCheckedEnclavesAndBadInputExits2) {
  Process list({"vlrr", "security", "list-enclaves", ks(), "--json"});
  ASSERT_TRUE(list.wait(30.0));
  EXPECT_EQ(list.exit_code(), 0);
  for (const char* e : {"/vlrr/nmpc", "/vlrr/autopilot", "/vlrr/safety_monitor", "/vlrr/simulator",
                        "/vlrr/mocap_ingest", "/vlrr/perception", "/vlrr/operator", "/vlrr/tools"})
    EXPECT_NE(list.out().find(std::string("\"") + e + "\""), std::string::npos) << e << " in " << list.out();
  EXPECT_EQ(vlrr_security({"check", ks()}), 0);
  std::string err;
  EXPECT_EQ(vlrr_security({"create-keystore", ks()}, &err), 2);
  EXPECT_NE(err.find("not empty"), std::string::npos) << err;
  EXPECT_EQ(vlrr_security({"add-enclave", ks(), "rogue"}, &err), 2);
  EXPECT_NE(err.find("unknown participant 'rogue'"), std::string::npos) << err;
  EXPECT_EQ(vlrr_security({"add-enclave", ks(), "nmpc"}, &err), 2);
  EXPECT_NE(err.find("already exists"), std::string::npos) << err;
  const fs::path file = base_dir() / "a_file";
  std::ofstream(file) << "x";
  EXPECT_EQ(vlrr_security({"create-keystore", (file / "ks").string()}, &err), 2);
  EXPECT_NE(err.find(file.string()), std::string::npos) << err;
  EXPECT_EQ(vlrr_security({"add-enclave", (base_dir() / "nowhere").string(), "nmpc"}, &err), 2);
  EXPECT_NE(err.find("no such keystore"), std::string::npos) << err;
}

// GIVEN a secure reader (simulator) and a secure writer (safety monitor) in another process
// THEN the commands arrive.
TEST_F(SecurityTest, GivenTwoSecureParticipantsThenDataFlows) {
  dds::Participant p("simulator", secure(ks(), "simulator"));
  CommandLog log;
  auto& r = listen(p, log);
  auto pub = approved_publisher(ks(), "safety_monitor", "monitor");
  ASSERT_TRUE(testing::eventually([&] { return log.count("monitor") >= 10; }, 30.0)) << pub->err();
  EXPECT_EQ(r.matched(), 1);
}

// GIVEN a secure system WHEN a participant without credentials listens and publishes
// approved commands THEN it discovers no topic, its commands never reach the secure reader,
// while a secure writer's still do.
TEST_F(SecurityTest, GivenNoCredentialsThenNothingDiscoveredAndNoCommandInjected) {
  dds::Participant p("simulator", secure(ks(), "simulator"));
  CommandLog log;
  auto& r = listen(p, log);
  auto good = approved_publisher(ks(), "safety_monitor", "monitor");
  ASSERT_TRUE(testing::eventually([&] { return log.count("monitor") >= 5; }, 30.0)) << good->err();

  // (The spy alone: two unauthenticated participants would of course see each other.)
  Process spy({"vlrr", "topic", "list", "-t", "--qos", local_qos(), "--domain", domain(), "--wait", "4"});
  ASSERT_TRUE(spy.wait(30.0));
  auto attacker = approved_publisher("", "", "attacker");
  EXPECT_EQ(spy.exit_code(), 0) << spy.err();
  EXPECT_EQ(spy.out().find("/vlrr/"), std::string::npos) << "an unauthenticated participant discovered:\n"
                                                          << spy.out();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  EXPECT_TRUE(attacker->running()) << attacker->err();
  EXPECT_EQ(log.count("attacker"), 0u);
  EXPECT_EQ(r.matched(), 1) << "only the secure writer matches";
  const size_t before = log.count("monitor");
  EXPECT_TRUE(testing::eventually([&] { return log.count("monitor") > before; }, 10.0));
}

// GIVEN valid credentials without the permission (perception may not write approved
// commands) THEN its writer is refused (exit 2, permissions named) and nothing arrives.
TEST_F(SecurityTest, GivenValidCredentialsWithoutPermissionThenWriterRefused) {
  dds::Participant p("simulator", secure(ks(), "simulator"));
  CommandLog log;
  auto& r = listen(p, log);
  auto rogue = approved_publisher(ks(), "perception", "perception");
  ASSERT_TRUE(rogue->wait(30.0));
  EXPECT_EQ(rogue->exit_code(), 2);
  EXPECT_NE(rogue->err().find("DDS-Security permissions"), std::string::npos) << rogue->err();
  EXPECT_EQ(log.total(), 0u);
  EXPECT_EQ(r.matched(), 0);
  // In this process too: the NMPC enclave may propose but not approve, nor read approved.
  dds::Participant nmpc("nmpc", secure(ks(), "nmpc"));
  EXPECT_THROW(nmpc.writer<CommandPST>(topics::control_approved()), ConfigError);
  EXPECT_NO_THROW(nmpc.writer<CommandPST>(topics::control_proposed()));
  EXPECT_THROW(listen(nmpc, log), ConfigError);
  // The operator's commands (hold, land, kill): the operator's enclave only.
  EXPECT_THROW(nmpc.writer<vlrr_msgs::msg::dds_::OperatorCommand_PubSubType>(topics::operator_command()), ConfigError);
  dds::Participant perception("perception", secure(ks(), "perception"));
  EXPECT_THROW(perception.writer<vlrr_msgs::msg::dds_::OperatorCommand_PubSubType>(topics::operator_command()),
               ConfigError);
  dds::Participant op("operator", secure(ks(), "operator"));
  EXPECT_NO_THROW(op.writer<vlrr_msgs::msg::dds_::OperatorCommand_PubSubType>(topics::operator_command()));
}

// GIVEN a permissions document edited to grant the approved commands THEN the participant
// is refused at creation: by our check (naming permissions.p7s) and by Fast DDS itself.
TEST_F(SecurityTest, GivenTamperedPermissionsThenParticipantRefused) {
  const fs::path copy = base_dir() / "tampered";
  fs::remove_all(copy);
  fs::copy(ks(), copy, fs::copy_options::recursive | fs::copy_options::copy_symlinks);
  const fs::path p7s = copy / "enclaves/vlrr/perception/permissions.p7s";
  std::ifstream in(p7s);
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  const std::string from = "<topic>rt/vlrr/mission/plan</topic>", to = "<topic>rt/vlrr/control/approved</topic>";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), to);
  std::ofstream(p7s, std::ios::trunc) << text;

  try {
    dds::Participant p("perception", secure(copy.string(), "perception"));
    ADD_FAILURE() << "a participant with tampered permissions was created";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("permissions.p7s"), std::string::npos) << e.what();
  }
  // Fast DDS's own check, without ours in front.
  namespace fdds = eprosima::fastdds::dds;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos q = factory->get_default_participant_qos();
  for (const auto& [k, v] : dds::security_properties((copy / "enclaves/vlrr/perception").string()))
    q.properties().properties().emplace_back(k, v);
  fdds::DomainParticipant* raw = factory->create_participant(testing::test_domain(), q);
  EXPECT_EQ(raw, nullptr) << "Fast DDS accepted tampered permissions";
  if (raw) factory->delete_participant(raw);
  // The untampered files with the same raw path are accepted (the check above is not vacuous).
  fdds::DomainParticipantQos ok = factory->get_default_participant_qos();
  for (const auto& [k, v] : dds::security_properties(ks() + "/enclaves/vlrr/perception"))
    ok.properties().properties().emplace_back(k, v);
  raw = factory->create_participant(testing::test_domain(), ok);
  EXPECT_NE(raw, nullptr);
  if (raw) factory->delete_participant(raw);
}

// GIVEN credentials of another keystore (a safety monitor of another lab) THEN its
// commands never reach this lab's simulator; and this lab's monitor does not reach a
// foreign simulator either.
TEST_F(SecurityTest, GivenCredentialsFromAnotherKeystoreThenRefused) {
  dds::Participant p("simulator", secure(ks(), "simulator"));
  CommandLog log;
  auto& r = listen(p, log);
  dds::Participant other("simulator", secure(foreign(), "simulator"));
  CommandLog other_log;
  listen(other, other_log);
  auto intruder = approved_publisher(foreign(), "safety_monitor", "intruder");
  auto good = approved_publisher(ks(), "safety_monitor", "monitor");
  ASSERT_TRUE(testing::eventually([&] { return log.count("monitor") >= 5; }, 30.0)) << good->err();
  ASSERT_TRUE(testing::eventually([&] { return other_log.count("intruder") >= 5; }, 30.0))
      << "the foreign keystore works with itself: " << intruder->err();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_EQ(log.count("intruder"), 0u);
  EXPECT_EQ(other_log.count("monitor"), 0u);
  EXPECT_EQ(r.matched(), 1);
}

// Keystore and enclave from the ROS 2 environment variables; a profile that turns
// security on without a keystore, and a missing enclave, are ConfigErrors naming what.
TEST_F(SecurityTest, GivenEnvironmentOrBadSettingsThenResolvedOrConfigError) {
  dds::QosOptions q;
  setenv("ROS_SECURITY_ENABLE", "true", 1);
  setenv("ROS_SECURITY_KEYSTORE", ks().c_str(), 1);
  auto c = dds::security_config(q, "nmpc");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->enclave, "/vlrr/nmpc");
  EXPECT_EQ(dds::security_config(q, "vlrr_cli")->enclave, "/vlrr/tools");
  setenv("ROS_SECURITY_ENCLAVE_OVERRIDE", "/vlrr/operator", 1);
  EXPECT_EQ(dds::security_config(q, "nmpc")->enclave, "/vlrr/operator");
  unsetenv("ROS_SECURITY_ENCLAVE_OVERRIDE");
  unsetenv("ROS_SECURITY_KEYSTORE");
  EXPECT_THROW(dds::security_config(q, "nmpc"), ConfigError);
  unsetenv("ROS_SECURITY_ENABLE");
  EXPECT_FALSE(dds::security_config(q, "nmpc"));

  try {
    dds::Participant p("rogue", secure(ks(), ""));
    ADD_FAILURE() << "created without an enclave";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("enclaves/vlrr/rogue"), std::string::npos) << e.what();
  }
  // qos/secure.xml names the plugins; without a keystore the participant must not start.
  Process tool({"vlrr", "topic", "list", "--qos", testing::source_dir() + "/qos/secure.xml", "--domain", domain(),
                "--wait", "0"});
  ASSERT_TRUE(tool.wait(30.0));
  EXPECT_EQ(tool.exit_code(), 2);
  EXPECT_NE(tool.err().find("no keystore"), std::string::npos) << tool.err();
}

}  // namespace
}  // namespace vlrr
