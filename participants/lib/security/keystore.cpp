#include "participants/lib/security/keystore.hpp"

#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include "participants/lib/security/documents.hpp"

namespace vlrr::security {

namespace fs = std::filesystem;

namespace {

constexpr int kValidityDays = 3650;  // 10 years, as SROS2

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

// The last OpenSSL error as text (and the queue cleared).
std::string ssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

[[noreturn]] void fail(const std::string& what) { throw KeystoreError(what); }

std::string bio_text(BIO* b) {
  BUF_MEM* m = nullptr;
  BIO_get_mem_ptr(b, &m);
  return m ? std::string(m->data, m->length) : std::string();
}

void write_file(const fs::path& p, const std::string& text, fs::perms mode) {
  {
    std::ofstream f(p, std::ios::binary);
    if (!f) fail(p.string() + ": cannot write");
    f << text;
    if (!f.flush()) fail(p.string() + ": cannot write");
  }
  std::error_code ec;
  fs::permissions(p, mode, ec);
  if (ec) fail(p.string() + ": cannot set permissions: " + ec.message());
}

Key new_p256_key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) fail("cannot generate an ECDSA P-256 key: " + ssl_error());
  return k;
}

std::string key_pem(EVP_PKEY* k) {
  Bio b(BIO_new(BIO_s_mem()));
  if (!PEM_write_bio_PrivateKey(b.get(), k, nullptr, nullptr, 0, nullptr, nullptr))
    fail("cannot encode a private key: " + ssl_error());
  return bio_text(b.get());
}

std::string cert_pem(X509* c) {
  Bio b(BIO_new(BIO_s_mem()));
  if (!PEM_write_bio_X509(b.get(), c)) fail("cannot encode a certificate: " + ssl_error());
  return bio_text(b.get());
}

Cert load_cert(const fs::path& p) {
  Bio b(BIO_new_file(p.c_str(), "r"));
  if (!b) fail(p.string() + ": cannot read");
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) fail(p.string() + ": not a PEM certificate (" + ssl_error() + ")");
  return c;
}

Key load_key(const fs::path& p) {
  Bio b(BIO_new_file(p.c_str(), "r"));
  if (!b) fail(p.string() + ": cannot read");
  Key k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) fail(p.string() + ": not a PEM private key (" + ssl_error() + ")");
  return k;
}

void add_ext(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (!ext || !X509_add_ext(cert, ext, -1)) {
    X509_EXTENSION_free(ext);
    fail(std::string("cannot add certificate extension ") + value + ": " + ssl_error());
  }
  X509_EXTENSION_free(ext);
}

// A certificate for `key` with subject CN=`cn`, signed by issuer (cert, key); self-signed
// when issuer is null. CA certificates may sign certificates and documents.
Cert make_cert(const std::string& cn, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, bool ca) {
  Cert c(X509_new());
  if (!c) fail("cannot allocate a certificate");
  X509_set_version(c.get(), 2);
  unsigned char serial[8];
  if (RAND_bytes(serial, sizeof serial) != 1) fail("no random bytes for a serial number: " + ssl_error());
  serial[0] &= 0x7f;  // positive
  BIGNUM* bn = BN_bin2bn(serial, sizeof serial, nullptr);
  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(c.get()));
  BN_free(bn);
  X509_gmtime_adj(X509_getm_notBefore(c.get()), -3600);  // an hour of clock skew between lab machines
  X509_gmtime_adj(X509_getm_notAfter(c.get()), static_cast<long>(kValidityDays) * 86400);
  X509_NAME* name = X509_get_subject_name(c.get());
  if (!X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>(cn.c_str()), -1,
                                  -1, 0))
    fail("bad certificate subject CN=" + cn + ": " + ssl_error());
  X509_set_issuer_name(c.get(), issuer ? X509_get_subject_name(issuer) : name);
  X509_set_pubkey(c.get(), key);
  X509* signer = issuer ? issuer : c.get();
  if (ca) {
    add_ext(c.get(), signer, NID_basic_constraints, "critical,CA:TRUE,pathlen:0");
    add_ext(c.get(), signer, NID_key_usage, "critical,digitalSignature,keyCertSign,cRLSign");
  } else {
    add_ext(c.get(), signer, NID_basic_constraints, "critical,CA:FALSE");
    add_ext(c.get(), signer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  add_ext(c.get(), signer, NID_subject_key_identifier, "hash");
  add_ext(c.get(), signer, NID_authority_key_identifier, "keyid:always");
  if (!X509_sign(c.get(), issuer_key ? issuer_key : key, EVP_sha256())) fail("cannot sign a certificate: " + ssl_error());
  return c;
}

// `text` signed by (cert, key) as S/MIME, detached, text: what `openssl smime -sign -text` writes.
std::string smime_sign(const std::string& text, X509* cert, EVP_PKEY* key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Pkcs7 p7(PKCS7_sign(cert, key, nullptr, in.get(), flags));
  if (!p7) fail("cannot sign a document: " + ssl_error());
  Bio out(BIO_new(BIO_s_mem()));
  if (!SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags)) fail("cannot write S/MIME: " + ssl_error());
  return bio_text(out.get());
}

std::string iso_utc(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

// A fresh hidden sibling of `target` to build in.
fs::path temp_sibling(const fs::path& target) {
  std::random_device rd;
  return target.parent_path() / ("." + target.filename().string() + ".tmp-" + std::to_string(getpid()) + "-" +
                                 std::to_string(rd()));
}

// Removes a temporary folder unless released.
struct TempDir {
  fs::path path;
  bool keep = false;
  ~TempDir() {
    std::error_code ec;
    if (!keep) fs::remove_all(path, ec);
  }
};

// Creates the temporary folder next to `target`: the first write, so its failure names the target.
void make_temp(const fs::path& tmp, const fs::path& target) {
  std::error_code ec;
  fs::create_directory(tmp, ec);
  if (ec) fail(target.string() + ": cannot write in " + target.parent_path().string() + ": " + ec.message());
}

void make_dirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) fail(p.string() + ": cannot create folder: " + ec.message());
}

void symlink_to(const fs::path& target, const fs::path& link) {
  std::error_code ec;
  fs::create_symlink(fs::relative(target, link.parent_path()), link, ec);
  if (ec) fail(link.string() + ": cannot create symlink: " + ec.message());
}

void move_into_place(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);  // replaces `to` only if it is an empty folder
  if (ec) fail(to.string() + ": cannot move the new files into place: " + ec.message());
}

const fs::perms kPublic = fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read;
const fs::perms kSecret = fs::perms::owner_read | fs::perms::owner_write;

struct Ca {
  Cert cert;
  Key key;
};
Ca load_ca(const fs::path& keystore, const std::string& which) {
  return Ca{load_cert(keystore / "public" / (which + ".cert.pem")), load_key(keystore / "private" / (which + ".key.pem"))};
}

bool is_keystore(const fs::path& dir) {
  return fs::exists(dir / "public" / "identity_ca.cert.pem") && fs::exists(dir / "public" / "permissions_ca.cert.pem");
}

void require_keystore(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail(dir.string() + ": no such keystore folder");
  if (!is_keystore(dir))
    fail(dir.string() + ": not a keystore (no public/identity_ca.cert.pem and public/permissions_ca.cert.pem; "
                        "make one with `vlrr security create-keystore`)");
}

}  // namespace

void create_keystore(const std::string& dir_in) {
  if (dir_in.empty()) fail("empty keystore folder name");
  const fs::path dir = fs::absolute(dir_in).lexically_normal();
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir)) fail(dir.string() + ": exists and is not a folder");
    if (!fs::is_empty(dir, ec)) fail(dir.string() + ": already exists and is not empty (is it a keystore already?)");
  }
  make_dirs(dir.parent_path());
  TempDir tmp{temp_sibling(dir)};
  make_temp(tmp.path, dir);
  make_dirs(tmp.path / "public");
  make_dirs(tmp.path / "private");
  make_dirs(tmp.path / "enclaves");
  fs::permissions(tmp.path / "private", fs::perms::owner_all, ec);

  for (const std::string which : {"identity_ca", "permissions_ca"}) {
    Key key = new_p256_key();
    Cert cert = make_cert(which == "identity_ca" ? "vlrr identity CA" : "vlrr permissions CA", key.get(), nullptr,
                          nullptr, true);
    write_file(tmp.path / "public" / (which + ".cert.pem"), cert_pem(cert.get()), kPublic);
    write_file(tmp.path / "private" / (which + ".key.pem"), key_pem(key.get()), kSecret);
  }
  symlink_to(tmp.path / "public" / "identity_ca.cert.pem", tmp.path / "public" / "ca.cert.pem");
  symlink_to(tmp.path / "private" / "identity_ca.key.pem", tmp.path / "private" / "ca.key.pem");

  const Ca perm = load_ca(tmp.path, "permissions_ca");
  const std::string gov = governance_xml();
  write_file(tmp.path / "enclaves" / "governance.xml", gov, kPublic);
  write_file(tmp.path / "enclaves" / "governance.p7s", smime_sign(gov, perm.cert.get(), perm.key.get()), kPublic);

  move_into_place(tmp.path, dir);
  tmp.keep = true;
}

std::string enclave_dir(const std::string& keystore, const std::string& path) {
  return (fs::path(keystore) / "enclaves" / fs::path(path).relative_path()).string();
}

std::string add_enclave(const std::string& keystore_in, const std::string& name_or_path) {
  const fs::path keystore = fs::absolute(keystore_in).lexically_normal();
  require_keystore(keystore);
  std::string path;
  try {
    path = enclave_path(name_or_path);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  const auto kind = find_enclave_kind(enclave_name(path));
  if (!kind) {
    std::string known;
    for (const auto& k : stack_enclaves()) known += (known.empty() ? "" : ", ") + k.name;
    fail("enclave '" + path + "': unknown participant '" + enclave_name(path) +
         "' (the topic registry grants permissions to: " + known + ")");
  }
  const fs::path dir = enclave_dir(keystore.string(), path);
  if (fs::exists(dir)) fail(dir.string() + ": enclave " + path + " already exists");
  make_dirs(dir.parent_path());
  TempDir tmp{temp_sibling(dir)};
  make_temp(tmp.path, dir);

  const Ca id = load_ca(keystore, "identity_ca");
  const Ca perm = load_ca(keystore, "permissions_ca");
  Key key = new_p256_key();
  Cert cert = make_cert(path, key.get(), id.cert.get(), id.key.get(), false);
  write_file(tmp.path / "cert.pem", cert_pem(cert.get()), kPublic);
  write_file(tmp.path / "key.pem", key_pem(key.get()), kSecret);
  symlink_to(keystore / "public" / "identity_ca.cert.pem", tmp.path / "identity_ca.cert.pem");
  symlink_to(keystore / "public" / "permissions_ca.cert.pem", tmp.path / "permissions_ca.cert.pem");
  symlink_to(keystore / "enclaves" / "governance.p7s", tmp.path / "governance.p7s");

  const std::time_t now = std::time(nullptr);
  const std::string doc = permissions_xml(path, grants_for(*kind), iso_utc(now - 86400),
                                          iso_utc(now + static_cast<std::time_t>(kValidityDays) * 86400));
  write_file(tmp.path / "permissions.xml", doc, kPublic);
  write_file(tmp.path / "permissions.p7s", smime_sign(doc, perm.cert.get(), perm.key.get()), kPublic);

  move_into_place(tmp.path, dir);
  tmp.keep = true;
  return path;
}

std::vector<std::string> list_enclaves(const std::string& keystore) {
  require_keystore(keystore);
  std::vector<std::string> out;
  const fs::path root = fs::path(keystore) / "enclaves";
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_directory()) continue;
    if (it->path().filename().string().rfind('.', 0) == 0) {  // a temporary folder being built
      it.disable_recursion_pending();
      continue;
    }
    if (fs::exists(it->path() / "cert.pem")) out.push_back("/" + fs::relative(it->path(), root).generic_string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> add_stack_enclaves(const std::string& keystore) {
  require_keystore(keystore);
  std::vector<std::string> added;
  for (const auto& k : stack_enclaves()) {
    const std::string path = enclave_path(k.name);
    if (!fs::exists(enclave_dir(keystore, path))) added.push_back(add_enclave(keystore, path));
  }
  return added;
}

bool verify_smime(const std::string& p7s_path, const std::string& ca_cert_path, std::string* content,
                  std::string* error) {
  try {
    const Cert ca = load_cert(ca_cert_path);
    Store store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca.get());
    Bio in(BIO_new_file(p7s_path.c_str(), "r"));
    if (!in) fail(p7s_path + ": cannot read");
    BIO* indata_raw = nullptr;
    Pkcs7 p7(SMIME_read_PKCS7(in.get(), &indata_raw));
    Bio indata(indata_raw);
    if (!p7) fail(p7s_path + ": not an S/MIME signed file (" + ssl_error() + ")");
    Bio out(BIO_new(BIO_s_mem()));
    if (PKCS7_verify(p7.get(), nullptr, store.get(), indata.get(), out.get(), PKCS7_TEXT) != 1)
      fail(p7s_path + ": signature does not verify against " + ca_cert_path + " (" + ssl_error() + ")");
    if (content) {  // the signed text is canonical (CRLF line ends): give it back as written
      *content = bio_text(out.get());
      std::string::size_type at = 0;
      while ((at = content->find("\r\n", at)) != std::string::npos) content->erase(at, 1);
    }
    return true;
  } catch (const KeystoreError& e) {
    if (error) *error = e.what();
    return false;
  }
}

bool verify_certificate(const std::string& cert_path, const std::string& ca_cert_path, std::string* error) {
  try {
    const Cert ca = load_cert(ca_cert_path);
    const Cert cert = load_cert(cert_path);
    Store store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca.get());
    StoreCtx ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1)
      fail(cert_path + ": does not chain to " + ca_cert_path + " (" +
           X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) + ")");
    return true;
  } catch (const KeystoreError& e) {
    if (error) *error = e.what();
    return false;
  }
}

std::string certificate_subject(const std::string& cert_path) {
  try {
    const Cert c = load_cert(cert_path);
    Bio b(BIO_new(BIO_s_mem()));
    X509_NAME_print_ex(b.get(), X509_get_subject_name(c.get()), 0, XN_FLAG_RFC2253);
    return bio_text(b.get());
  } catch (const KeystoreError&) {
    return {};
  }
}

std::vector<std::string> check_enclave(const std::string& dir_in) {
  const fs::path dir(dir_in);
  std::vector<std::string> problems;
  if (!fs::is_directory(dir)) return {dir.string() + ": no such enclave folder"};
  for (const char* f : {"cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem", "governance.p7s",
                        "permissions.p7s"})
    if (!std::ifstream(dir / f)) problems.push_back((dir / f).string() + ": missing or unreadable");
  if (!problems.empty()) return problems;
  const std::string cert = (dir / "cert.pem").string();
  const std::string perm_ca = (dir / "permissions_ca.cert.pem").string();
  std::string err;
  if (!verify_certificate(cert, (dir / "identity_ca.cert.pem").string(), &err)) problems.push_back(err);
  try {
    const Cert c = load_cert(cert);
    const Key k = load_key(dir / "key.pem");
    if (X509_check_private_key(c.get(), k.get()) != 1) {
      ERR_clear_error();
      problems.push_back((dir / "key.pem").string() + ": does not match " + cert);
    }
  } catch (const KeystoreError& e) {
    problems.push_back(e.what());
  }
  std::string text;
  if (!verify_smime((dir / "governance.p7s").string(), perm_ca, &text, &err)) problems.push_back(err);
  if (!verify_smime((dir / "permissions.p7s").string(), perm_ca, &text, &err)) {
    problems.push_back(err);
  } else {
    const std::string subject = certificate_subject(cert);
    if (text.find("<subject_name>" + subject + "</subject_name>") == std::string::npos)
      problems.push_back((dir / "permissions.p7s").string() + ": grants no permissions to " + subject + " of " + cert);
  }
  return problems;
}

}  // namespace vlrr::security
