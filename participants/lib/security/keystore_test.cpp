// Keystore and documents without DDS: the layout SROS2 uses, certificates that chain to
// their CA and S/MIME documents that verify, checked with this library and with the
// openssl command line; least privilege from the topic registry; bad input refused with
// nothing left half-made.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "participants/lib/base/topics.hpp"
#include "participants/lib/security/documents.hpp"
#include "participants/lib/security/keystore.hpp"

namespace vlrr::security {
namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vlrr_keystore_test_" + std::to_string(getpid())) / name;
  fs::remove_all(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Runs a shell command; its exit code.
int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// Every entry below `dir` (for "nothing left behind" checks).
std::vector<std::string> tree(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.push_back(fs::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

class KeystoreTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ks_ = new fs::path(fresh("ks"));
    create_keystore(ks_->string());
    add_stack_enclaves(ks_->string());
  }
  static void TearDownTestSuite() {
    fs::remove_all(ks_->parent_path());
    delete ks_;
  }
  static fs::path* ks_;
};
fs::path* KeystoreTest::ks_ = nullptr;

// GIVEN a new keystore THEN it has SROS2's layout, its CA keys are private, and the
// governance document is signed by the permissions CA (openssl smime agrees), not by the identity CA.
TEST_F(KeystoreTest, GivenNewKeystoreThenLayoutKeysAndGovernanceAreRight) {
  const fs::path& k = *ks_;
  for (const char* f : {"public/identity_ca.cert.pem", "public/permissions_ca.cert.pem", "public/ca.cert.pem",
                        "private/identity_ca.key.pem", "private/permissions_ca.key.pem", "private/ca.key.pem",
                        "enclaves/governance.xml", "enclaves/governance.p7s"})
    EXPECT_TRUE(fs::exists(k / f)) << f;
  struct stat st {};
  ASSERT_EQ(stat((k / "private/identity_ca.key.pem").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0077, 0u) << "CA key readable by others";
  std::string text, err;
  EXPECT_TRUE(verify_smime((k / "enclaves/governance.p7s").string(), (k / "public/permissions_ca.cert.pem").string(),
                           &text, &err))
      << err;
  EXPECT_EQ(text, slurp(k / "enclaves/governance.xml"));
  EXPECT_FALSE(verify_smime((k / "enclaves/governance.p7s").string(), (k / "public/identity_ca.cert.pem").string(),
                            nullptr, &err));
  EXPECT_EQ(sh("openssl smime -verify -text -in " + (k / "enclaves/governance.p7s").string() + " -CAfile " +
               (k / "public/permissions_ca.cert.pem").string()),
            0);
  // ECDSA P-256 CAs, as SROS2 makes them.
  EXPECT_EQ(sh("openssl x509 -in " + (k / "public/identity_ca.cert.pem").string() +
               " -noout -text | grep -q 'ASN1 OID: prime256v1'"),
            0);
  const std::string gov = slurp(k / "enclaves/governance.xml");
  EXPECT_NE(gov.find("<allow_unauthenticated_participants>false<"), std::string::npos);
  EXPECT_NE(gov.find("<rtps_protection_kind>ENCRYPT<"), std::string::npos);
  EXPECT_NE(gov.find("<discovery_protection_kind>ENCRYPT<"), std::string::npos);
  EXPECT_NE(gov.find("<data_protection_kind>ENCRYPT<"), std::string::npos);
}

// GIVEN every stack enclave added THEN each certificate (CN = enclave path) chains to the
// identity CA, each permissions document verifies against the permissions CA, and the
// enclave folder checks clean.
TEST_F(KeystoreTest, GivenStackEnclavesThenCertificatesChainAndDocumentsVerify) {
  const auto enclaves = list_enclaves(ks_->string());
  ASSERT_EQ(enclaves.size(), stack_enclaves().size());
  for (const auto& e : enclaves) {
    const fs::path d = enclave_dir(ks_->string(), e);
    EXPECT_TRUE(check_enclave(d.string()).empty()) << e << ": " << check_enclave(d.string()).front();
    EXPECT_EQ(certificate_subject((d / "cert.pem").string()), "CN=" + e);
    EXPECT_EQ(sh("openssl verify -CAfile " + (d / "identity_ca.cert.pem").string() + " " + (d / "cert.pem").string()), 0)
        << e;
    EXPECT_NE(sh("openssl verify -CAfile " + (d / "permissions_ca.cert.pem").string() + " " + (d / "cert.pem").string()),
              0)
        << e << ": chains to the wrong CA";
    EXPECT_EQ(sh("openssl smime -verify -text -in " + (d / "permissions.p7s").string() + " -CAfile " +
                 (d / "permissions_ca.cert.pem").string()),
              0)
        << e;
  }
  EXPECT_TRUE(contains(enclaves, "/vlrr/safety_monitor"));
  EXPECT_TRUE(contains(enclaves, "/vlrr/tools"));
}

// GIVEN the registry THEN only the safety monitor may publish approved commands, only the
// controllers (nmpc, autopilot) proposed ones; everyone has the ROS graph topic both ways;
// tools read everything and write only the mission request.
TEST(Documents, GivenRegistryThenGrantsAreLeastPrivilege) {
  const std::string approved = topics::dds_topic_name(topics::control_approved().ros_name);
  const std::string proposed = topics::dds_topic_name(topics::control_proposed().ros_name);
  for (const auto& k : stack_enclaves()) {
    const Grants g = grants_for(k);
    EXPECT_EQ(contains(g.publish, approved), k.name == "safety_monitor") << k.name;
    EXPECT_EQ(contains(g.publish, proposed), k.name == "nmpc" || k.name == "autopilot") << k.name;
    EXPECT_TRUE(contains(g.publish, kRosDiscoveryInfo)) << k.name;
    EXPECT_TRUE(contains(g.subscribe, kRosDiscoveryInfo)) << k.name;
    EXPECT_FALSE(contains(g.publish, "*")) << k.name;
  }
  const Grants sim = grants_for(*find_enclave_kind("simulator"));
  EXPECT_TRUE(contains(sim.subscribe, approved));
  EXPECT_FALSE(contains(sim.subscribe, proposed)) << "the plant must fly only approved commands";
  const Grants tools = grants_for(*find_enclave_kind("tools"));
  EXPECT_EQ(tools.publish, (std::vector<std::string>{"rt/vlrr/mission/request", kRosDiscoveryInfo}));
  EXPECT_TRUE(contains(tools.subscribe, "*"));
  EXPECT_TRUE(contains(grants_for(*find_enclave_kind("mocap_ingest")).publish, "rt/vlrr/mocap/*/pose"));
  const std::string doc = permissions_xml("/vlrr/nmpc", grants_for(*find_enclave_kind("nmpc")), "2020-01-01T00:00:00",
                                          "2030-01-01T00:00:00");
  EXPECT_NE(doc.find("<subject_name>CN=/vlrr/nmpc</subject_name>"), std::string::npos);
  EXPECT_NE(doc.find("<default>DENY</default>"), std::string::npos);
}

// Enclave names: "nmpc" means /vlrr/nmpc; dots, empty components and odd characters are refused.
TEST(Documents, GivenEnclaveNamesThenPathsAreNormalizedOrRefused) {
  EXPECT_EQ(enclave_path("nmpc"), "/vlrr/nmpc");
  EXPECT_EQ(enclave_path("/lab2/nmpc"), "/lab2/nmpc");
  for (const char* bad : {"", "/", "/vlrr//nmpc", "/vlrr/nmpc/", "../nmpc", "/vlrr/nm pc", "/vlrr/a.b"})
    EXPECT_THROW(enclave_path(bad), std::invalid_argument) << bad;
}

// GIVEN a tampered permissions document or one signed by another keystore's CA THEN the
// enclave check names permissions.p7s.
TEST_F(KeystoreTest, GivenTamperedOrForeignPermissionsThenCheckNamesTheFile) {
  const fs::path other = fresh("other");
  create_keystore(other.string());
  add_enclave(other.string(), "perception");
  const fs::path mine = enclave_dir(ks_->string(), "/vlrr/perception");
  const fs::path copy = fresh("copy");
  fs::create_directories(copy);
  for (const char* f : {"cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem", "governance.p7s",
                        "permissions.p7s"})
    fs::copy_file(mine / f, copy / f);
  // Grant itself the approved commands by editing the signed text.
  std::string p7s = slurp(copy / "permissions.p7s");
  const auto at = p7s.find("<topic>rt/vlrr/mission/plan</topic>");
  ASSERT_NE(at, std::string::npos);
  p7s.replace(at, 35, "<topic>rt/vlrr/control/approved</topic>");
  fs::remove(copy / "permissions.p7s");
  std::ofstream(copy / "permissions.p7s") << p7s;
  auto problems = check_enclave(copy.string());
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.front().find("permissions.p7s"), std::string::npos) << problems.front();
  EXPECT_NE(sh("openssl smime -verify -text -in " + (copy / "permissions.p7s").string() + " -CAfile " +
               (copy / "permissions_ca.cert.pem").string()),
            0);
  // The other keystore's permissions with this keystore's CAs: refused too, and so is its certificate.
  fs::remove(copy / "permissions.p7s");
  fs::copy_file(enclave_dir(other.string(), "/vlrr/perception") + "/permissions.p7s", copy / "permissions.p7s");
  problems = check_enclave(copy.string());
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.front().find("permissions.p7s"), std::string::npos) << problems.front();
  std::string err;
  EXPECT_FALSE(verify_certificate(enclave_dir(other.string(), "/vlrr/perception") + "/cert.pem",
                                  (*ks_ / "public/identity_ca.cert.pem").string(), &err));
  // A key that is not the certificate's.
  fs::remove(copy / "key.pem");
  fs::copy_file(enclave_dir(other.string(), "/vlrr/perception") + "/key.pem", copy / "key.pem");
  problems = check_enclave(copy.string());
  EXPECT_TRUE(std::any_of(problems.begin(), problems.end(),
                          [](const std::string& p) { return p.find("key.pem: does not match") != std::string::npos; }));
  fs::remove(copy / "cert.pem");
  problems = check_enclave(copy.string());
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.front().find("cert.pem: missing"), std::string::npos);
}

// Bad input: an existing keystore, an unknown or existing enclave, a folder that cannot
// be made, a folder that is not a keystore: a KeystoreError naming it, nothing changed.
TEST_F(KeystoreTest, GivenBadInputThenErrorAndNothingHalfMade) {
  const auto before = tree(*ks_);
  EXPECT_THROW(create_keystore(ks_->string()), KeystoreError);
  EXPECT_THROW(add_enclave(ks_->string(), "rogue"), KeystoreError);
  EXPECT_THROW(add_enclave(ks_->string(), "/vlrr/nmpc"), KeystoreError);
  EXPECT_THROW(add_enclave(ks_->string(), "/vlrr/../nmpc"), KeystoreError);
  EXPECT_EQ(tree(*ks_), before);
  try {
    add_enclave(ks_->string(), "rogue");
  } catch (const KeystoreError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown participant 'rogue'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("safety_monitor"), std::string::npos) << e.what();
  }

  const fs::path base = fresh("bad");
  fs::create_directories(base);
  std::ofstream(base / "a_file") << "x";
  EXPECT_THROW(create_keystore((base / "a_file" / "ks").string()), KeystoreError);
  EXPECT_THROW(create_keystore((base / "a_file").string()), KeystoreError);
  EXPECT_THROW(add_enclave((base / "nothing").string(), "nmpc"), KeystoreError);
  EXPECT_THROW(add_enclave(base.string(), "nmpc"), KeystoreError);  // a folder, not a keystore
  EXPECT_EQ(tree(base), std::vector<std::string>{"a_file"});
  // An empty folder may become a keystore.
  fs::create_directories(base / "empty");
  EXPECT_NO_THROW(create_keystore((base / "empty").string()));
  EXPECT_TRUE(list_enclaves((base / "empty").string()).empty());
  EXPECT_EQ(add_stack_enclaves((base / "empty").string()).size(), stack_enclaves().size());
  EXPECT_TRUE(add_stack_enclaves((base / "empty").string()).empty());
}

}  // namespace
}  // namespace vlrr::security
