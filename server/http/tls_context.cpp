#include "server/http/tls_context.hpp"

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>

#include <boost/asio/ssl/context.hpp>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <utility>
#include <vector>

namespace bead::server {

namespace ssl = boost::asio::ssl;

namespace {

constexpr std::size_t kFileLimit = 1024 * 1024;  // far more than any PEM chain

struct BioFree {
  void operator()(BIO* bio) const { BIO_free(bio); }
};
struct X509Free {
  void operator()(X509* cert) const { X509_free(cert); }
};
struct PkeyFree {
  void operator()(EVP_PKEY* key) const { EVP_PKEY_free(key); }
};
using Bio = std::unique_ptr<BIO, BioFree>;
using Cert = std::unique_ptr<X509, X509Free>;
using Pkey = std::unique_ptr<EVP_PKEY, PkeyFree>;

// Never prompts on the terminal for a passphrase (OpenSSL's default would): an encrypted
// key simply fails to load.
int no_passphrase(char*, int, int, void*) {
  return 0;
}

// The most specific reason OpenSSL gave, and the error queue cleared.
std::string openssl_reason() {
  const unsigned long code = ERR_peek_last_error();
  const char* reason = code != 0 ? ERR_reason_error_string(code) : nullptr;
  ERR_clear_error();
  return reason != nullptr ? reason : "unknown OpenSSL error";
}

engine::Error tls_error(std::string message, std::string field) {
  return engine::Error{engine::ErrorCode::tls_failed, std::move(message), std::move(field)};
}

engine::Result<std::string> read_file(const std::string& path, const std::string& what,
                                      const std::string& field) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    return tls_error("cannot read the " + what + " " + path + ": " +
                         (error != 0 ? std::strerror(error) : "cannot open it"),
                     field);
  }
  std::string text;
  char buffer[4096];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kFileLimit) {
      return tls_error("the " + what + " " + path + " is larger than 1 MiB: not a PEM file", field);
    }
  }
  if (in.bad()) return tls_error("cannot read the " + what + " " + path, field);
  return text;
}

Bio memory_bio(const std::string& text) {
  return Bio{BIO_new_mem_buf(text.data(), static_cast<int>(text.size()))};
}

}  // namespace

engine::Result<std::shared_ptr<ssl::context>> make_tls_context(const std::string& cert_file,
                                                               const std::string& key_file) {
  if (cert_file.empty() || key_file.empty()) {
    const bool no_cert = cert_file.empty();
    return tls_error(std::string{"TLS needs both a certificate file and a key file: the "} +
                         (no_cert ? "certificate" : "key") + " file (" +
                         (no_cert ? "tls_cert_file" : "tls_key_file") + ") is not set",
                     no_cert ? "tls_cert_file" : "tls_key_file");
  }
  const std::string cert_what = "TLS certificate file";
  const std::string key_what = "TLS key file";
  auto cert_text = read_file(cert_file, cert_what, "tls_cert_file");
  if (!cert_text) return cert_text.error();
  auto key_text = read_file(key_file, key_what, "tls_key_file");
  if (!key_text) return key_text.error();

  ERR_clear_error();
  // The certificate chain: the server's own certificate, then the intermediates.
  Bio cert_bio = memory_bio(*cert_text);
  if (!cert_bio) return tls_error("out of memory reading " + cert_file, "tls_cert_file");
  Cert cert{PEM_read_bio_X509_AUX(cert_bio.get(), nullptr, no_passphrase, nullptr)};
  if (!cert) {
    return tls_error("the " + cert_what + " " + cert_file +
                         " holds no PEM certificate (\"-----BEGIN CERTIFICATE-----\"; OpenSSL: " +
                         openssl_reason() + ")",
                     "tls_cert_file");
  }
  std::vector<Cert> chain;
  while (X509* next = PEM_read_bio_X509(cert_bio.get(), nullptr, no_passphrase, nullptr)) {
    chain.emplace_back(next);
  }
  ERR_clear_error();  // the end of the file ends the loop with an error

  Bio key_bio = memory_bio(*key_text);
  if (!key_bio) return tls_error("out of memory reading " + key_file, "tls_key_file");
  Pkey key{PEM_read_bio_PrivateKey(key_bio.get(), nullptr, no_passphrase, nullptr)};
  if (!key && key_text->find("ENCRYPTED") != std::string::npos) {
    ERR_clear_error();
    return tls_error("the " + key_what + " " + key_file +
                         " is encrypted: the server cannot ask for its passphrase (decrypt it "
                         "with: openssl pkey -in " +
                         key_file + " -out PLAIN.pem)",
                     "tls_key_file");
  }
  if (!key) {
    return tls_error("the " + key_what + " " + key_file +
                         " holds no usable private key (expected an unencrypted PEM key, such as "
                         "\"-----BEGIN PRIVATE KEY-----\"; OpenSSL: " +
                         openssl_reason() + ")",
                     "tls_key_file");
  }

  auto context = std::make_shared<ssl::context>(ssl::context::tls_server);
  SSL_CTX* handle = context->native_handle();
  SSL_CTX_set_default_passwd_cb(handle, no_passphrase);
  if (SSL_CTX_set_min_proto_version(handle, TLS1_2_VERSION) != 1) {
    return tls_error("cannot require TLS 1.2: " + openssl_reason(), "");
  }
  context->set_options(ssl::context::default_workarounds | ssl::context::no_compression |
                       ssl::context::single_dh_use);
  SSL_CTX_set_options(handle, SSL_OP_NO_RENEGOTIATION | SSL_OP_CIPHER_SERVER_PREFERENCE);

  if (SSL_CTX_use_certificate(handle, cert.get()) != 1) {
    return tls_error("cannot use the certificate of the " + cert_what + " " + cert_file + ": " +
                         openssl_reason(),
                     "tls_cert_file");
  }
  for (auto& intermediate : chain) {
    // add0: the context takes the certificate over.
    if (SSL_CTX_add0_chain_cert(handle, intermediate.get()) != 1) {
      return tls_error("cannot use a chain certificate of the " + cert_what + " " + cert_file +
                           ": " + openssl_reason(),
                       "tls_cert_file");
    }
    (void)intermediate.release();
  }
  if (SSL_CTX_use_PrivateKey(handle, key.get()) != 1 || SSL_CTX_check_private_key(handle) != 1) {
    const std::string reason = openssl_reason();
    return tls_error("the " + key_what + " " + key_file + " does not match the certificate in " +
                         cert_file + ": " + reason,
                     "tls_key_file");
  }
  ERR_clear_error();
  return context;
}

}  // namespace bead::server
