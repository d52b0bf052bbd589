// The server's TLS context (Asio SSL over OpenSSL) from a PEM certificate chain and its PEM
// private key: TLS 1.2 or later, no compression, no renegotiation, and the key checked
// against the certificate. Errors name the file and say what is wrong with it.
#pragma once

#include <memory>
#include <string>

#include "engine/core/result.hpp"

namespace boost::asio::ssl {
class context;
}

namespace bead::server {

// `cert_file`: the server's certificate first, then any intermediate certificates.
// `key_file`: its private key, not encrypted (an encrypted key is refused, never prompted
// for). Errors have the code "tls_failed" and the field "tls_cert_file" or "tls_key_file":
// a file that cannot be read ("cannot read the TLS certificate file /etc/x.pem: No such
// file or directory"), that holds no certificate or key, or a key that does not belong to
// the certificate; both paths must be set.
engine::Result<std::shared_ptr<boost::asio::ssl::context>> make_tls_context(
    const std::string& cert_file, const std::string& key_file);

}  // namespace bead::server
