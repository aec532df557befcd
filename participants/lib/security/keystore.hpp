// An SROS2-layout DDS-Security keystore, made with OpenSSL's libcrypto (no DDS include):
//
//   DIR/public/identity_ca.cert.pem     identity CA (ECDSA P-256, self-signed): signs enclave certificates
//   DIR/public/permissions_ca.cert.pem  permissions CA (ECDSA P-256, self-signed): signs the documents
//   DIR/public/ca.cert.pem              -> identity_ca.cert.pem (SROS2's name)
//   DIR/private/{identity_ca,permissions_ca}.key.pem, ca.key.pem -> identity_ca.key.pem  (mode 0600)
//   DIR/enclaves/governance.xml, governance.p7s
//   DIR/enclaves/<enclave path>/cert.pem, key.pem           CN=<enclave path>, by the identity CA
//                              /identity_ca.cert.pem, permissions_ca.cert.pem, governance.p7s  (symlinks)
//                              /permissions.xml, permissions.p7s   from the topic registry
//
// Documents are S/MIME signed (detached, text), as `openssl smime -sign -text` does and as
// Fast DDS's Access-Permissions plugin verifies them. Every operation builds into a hidden
// temporary folder and renames it into place, so a failure leaves nothing half-made.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace vlrr::security {

// Bad input or a failed operation on a keystore; the message names the path.
class KeystoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Creates a keystore in `dir` (created with its parents; it must not exist or be empty).
void create_keystore(const std::string& dir);
// Adds enclave `name_or_path` ("nmpc" is "/vlrr/nmpc"); its last component must be a
// stack enclave (documents.hpp), and it must not exist yet. Returns the enclave path.
std::string add_enclave(const std::string& keystore, const std::string& name_or_path);
// Adds /vlrr/<name> for every stack enclave not yet in the keystore; returns those added.
std::vector<std::string> add_stack_enclaves(const std::string& keystore);
// Enclave paths in the keystore, sorted.
std::vector<std::string> list_enclaves(const std::string& keystore);
// DIR/enclaves/<enclave path>.
std::string enclave_dir(const std::string& keystore, const std::string& enclave_path);

// What is wrong with an enclave folder, one line per problem naming the file: a file
// missing or unreadable, a certificate that does not chain to identity_ca.cert.pem or is
// out of its validity, a key that does not match it, a document whose signature does not
// verify against permissions_ca.cert.pem, permissions for another subject. Empty: usable.
std::vector<std::string> check_enclave(const std::string& enclave_dir);

// Building blocks, also for tests.
// Verifies an S/MIME file against a CA certificate file; on success the signed text is
// stored in `content`. False with the reason in `error` otherwise.
bool verify_smime(const std::string& p7s_path, const std::string& ca_cert_path, std::string* content,
                  std::string* error);
// Verifies that `cert_path` chains to the CA of `ca_cert_path` and is valid now.
bool verify_certificate(const std::string& cert_path, const std::string& ca_cert_path, std::string* error);
// The subject of a certificate file in RFC 2253 form ("CN=/vlrr/nmpc"); empty on error.
std::string certificate_subject(const std::string& cert_path);

}  // namespace vlrr::security
