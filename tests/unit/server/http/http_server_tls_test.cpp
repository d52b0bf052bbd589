// HttpServer with TLS (ServerConfig::tls_cert_file / tls_key_file): HTTPS and WSS over real
// connections with a self-signed certificate made at test time, the handshake timeout, plain
// HTTP on the TLS port, and the startup errors for unusable certificate and key files.
#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <atomic>
#include <boost/asio/ssl.hpp>
#include <boost/beast/ssl.hpp>
#include <chrono>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>

#include "server/http/http_server.hpp"
#include "tests/unit/db/test_support.hpp"
#include "tests/unit/server/test_client.hpp"

namespace bead::server {
namespace {

using namespace test;
using db::testing::TempDir;
namespace ssl = boost::asio::ssl;
using TlsClientStream = beast::ssl_stream<beast::tcp_stream>;

// --- a self-signed certificate for 127.0.0.1 -------------------------------------------------

struct KeyPair {
  std::string cert;  // PEM file paths
  std::string key;
};

struct PkeyFree {
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
};
struct X509Free {
  void operator()(X509* p) const { X509_free(p); }
};
struct BioFree {
  void operator()(BIO* p) const { BIO_free(p); }
};

// An EC P-256 key and a self-signed certificate for IP 127.0.0.1 and localhost, written as
// `<name>.crt` and `<name>.key` into `dir`; with `passphrase` the key file is encrypted.
KeyPair make_self_signed(const TempDir& dir, const std::string& name,
                         const std::string& passphrase = {}) {
  KeyPair files{dir.file(name + ".crt"), dir.file(name + ".key")};
  std::unique_ptr<EVP_PKEY, PkeyFree> key{EVP_EC_gen("P-256")};
  EXPECT_TRUE(key);
  std::unique_ptr<X509, X509Free> cert{X509_new()};
  X509_set_version(cert.get(), 2);
  ASN1_INTEGER_set(X509_get_serialNumber(cert.get()), 1);
  X509_gmtime_adj(X509_getm_notBefore(cert.get()), -3600);
  X509_gmtime_adj(X509_getm_notAfter(cert.get()), 24 * 3600);
  X509_set_pubkey(cert.get(), key.get());
  X509_NAME* subject = X509_get_subject_name(cert.get());
  X509_NAME_add_entry_by_txt(subject, "CN", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>("bead test"), -1, -1, 0);
  X509_set_issuer_name(cert.get(), subject);
  X509V3_CTX v3;
  X509V3_set_ctx_nodb(&v3);
  X509V3_set_ctx(&v3, cert.get(), cert.get(), nullptr, nullptr, 0);
  X509_EXTENSION* san =
      X509V3_EXT_conf_nid(nullptr, &v3, NID_subject_alt_name, "IP:127.0.0.1,DNS:localhost");
  EXPECT_NE(san, nullptr);
  X509_add_ext(cert.get(), san, -1);
  X509_EXTENSION_free(san);
  EXPECT_GT(X509_sign(cert.get(), key.get(), EVP_sha256()), 0);

  std::unique_ptr<BIO, BioFree> cert_out{BIO_new_file(files.cert.c_str(), "w")};
  EXPECT_EQ(PEM_write_bio_X509(cert_out.get(), cert.get()), 1);
  std::unique_ptr<BIO, BioFree> key_out{BIO_new_file(files.key.c_str(), "w")};
  if (passphrase.empty()) {
    EXPECT_EQ(
        PEM_write_bio_PrivateKey(key_out.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr),
        1);
  } else {
    EXPECT_EQ(PEM_write_bio_PKCS8PrivateKey(key_out.get(), key.get(), EVP_aes_128_cbc(),
                                            passphrase.data(), static_cast<int>(passphrase.size()),
                                            nullptr, nullptr),
              1);
  }
  return files;
}

// --- TLS clients with deadlines (as test_client.hpp's, over an ssl_stream) ------------------

// Trusts only `ca_file` and checks that the certificate is for 127.0.0.1.
ssl::context client_context(const std::string& ca_file) {
  ssl::context context{ssl::context::tls_client};
  context.load_verify_file(ca_file);
  context.set_verify_mode(ssl::verify_peer);
  return context;
}

class TlsHttpClient {
 public:
  TlsHttpClient(std::uint16_t port, const std::string& ca_file)
      : port_(port), context_(client_context(ca_file)), stream_(driver_.ioc(), context_) {
    stream_.set_verify_callback(ssl::host_name_verification("127.0.0.1"));
  }

  beast::error_code connect() {
    const tcp::endpoint ep{net::ip::make_address("127.0.0.1"), port_};
    auto& lowest = beast::get_lowest_layer(stream_);
    auto ec = driver_.await([&](auto h) { lowest.async_connect(ep, h); }, [&] { lowest.cancel(); });
    if (ec) return ec;
    return driver_.await([&](auto h) { stream_.async_handshake(ssl::stream_base::client, h); },
                         [&] { lowest.cancel(); });
  }

  beast::error_code send(http::request<http::string_body> req, ClientResponse& res) {
    req.set(http::field::host, "127.0.0.1");
    req.prepare_payload();
    auto& lowest = beast::get_lowest_layer(stream_);
    auto ec = driver_.await([&](auto h) { http::async_write(stream_, req, h); },
                            [&] { lowest.cancel(); });
    if (ec) return ec;
    return read(res);
  }

  beast::error_code write_raw(const std::string& data) {
    auto& lowest = beast::get_lowest_layer(stream_);
    return driver_.await([&](auto h) { net::async_write(stream_, net::buffer(data), h); },
                         [&] { lowest.cancel(); });
  }

  beast::error_code read(ClientResponse& res) {
    http::response_parser<http::string_body> parser;
    parser.body_limit(64 * 1024 * 1024);
    auto& lowest = beast::get_lowest_layer(stream_);
    const auto ec = driver_.await([&](auto h) { http::async_read(stream_, buffer_, parser, h); },
                                  [&] { lowest.cancel(); });
    if (!ec) res = parser.release();
    return ec;
  }

  // Connects if needed and sends one request; fails the test on a transport error.
  ClientResponse request(http::verb verb, const std::string& target, bool keep_alive = true) {
    if (!connected_) {
      const auto ec = connect();
      EXPECT_FALSE(ec) << ec.message();
      connected_ = !ec;
    }
    http::request<http::string_body> req{verb, target, 11};
    req.keep_alive(keep_alive);
    ClientResponse res;
    const auto ec = send(std::move(req), res);
    EXPECT_FALSE(ec) << verb << " " << target << ": " << ec.message();
    return res;
  }

  // The next read's error: eof when the server ended the TLS session with close_notify.
  beast::error_code read_end() {
    char byte = 0;
    auto& lowest = beast::get_lowest_layer(stream_);
    return driver_.await([&](auto h) { stream_.async_read_some(net::buffer(&byte, 1), h); },
                         [&] { lowest.cancel(); }, 3000ms);
  }

  TlsClientStream& stream() { return stream_; }

 private:
  std::uint16_t port_;
  Driver driver_;
  ssl::context context_;
  TlsClientStream stream_;
  beast::flat_buffer buffer_;
  bool connected_ = false;
};

class TlsWsClient {
 public:
  TlsWsClient(std::uint16_t port, const std::string& ca_file)
      : port_(port), context_(client_context(ca_file)), ws_(driver_.ioc(), context_) {
    ws_.next_layer().set_verify_callback(ssl::host_name_verification("127.0.0.1"));
  }

  beast::error_code connect(const std::string& target, websocket::response_type& response) {
    const tcp::endpoint ep{net::ip::make_address("127.0.0.1"), port_};
    auto& lowest = beast::get_lowest_layer(ws_);
    auto ec = driver_.await([&](auto h) { lowest.async_connect(ep, h); }, [&] { lowest.cancel(); });
    if (ec) return ec;
    ec = driver_.await(
        [&](auto h) { ws_.next_layer().async_handshake(ssl::stream_base::client, h); },
        [&] { lowest.cancel(); });
    if (ec) return ec;
    return driver_.await([&](auto h) { ws_.async_handshake(response, "127.0.0.1", target, h); },
                         [&] { lowest.cancel(); });
  }

  beast::error_code read(std::string& text) {
    beast::flat_buffer buffer;
    auto& lowest = beast::get_lowest_layer(ws_);
    const auto ec =
        driver_.await([&](auto h) { ws_.async_read(buffer, h); }, [&] { lowest.cancel(); });
    if (!ec) text = beast::buffers_to_string(buffer.data());
    return ec;
  }

  beast::error_code write(const std::string& text) {
    auto& lowest = beast::get_lowest_layer(ws_);
    ws_.text(true);
    return driver_.await([&](auto h) { ws_.async_write(net::buffer(text), h); },
                         [&] { lowest.cancel(); });
  }

  beast::error_code close() {
    auto& lowest = beast::get_lowest_layer(ws_);
    return driver_.await([&](auto h) { ws_.async_close(websocket::close_code::normal, h); },
                         [&] { lowest.cancel(); });
  }

 private:
  std::uint16_t port_;
  Driver driver_;
  ssl::context context_;
  websocket::stream<TlsClientStream> ws_;
};

// --- routes ----------------------------------------------------------------------------------

// Pieces "0:aaaa...", "1:bbbb...", ... of 10 kB each.
class PieceStream final : public BodyStream {
 public:
  explicit PieceStream(int pieces) : pieces_(pieces) {}
  engine::Result<bool> next(std::string& out) override {
    out += piece(i_);
    return ++i_ < pieces_;
  }
  static std::string piece(int i) {
    return std::to_string(i) + ":" + std::string(10'000, static_cast<char>('a' + i % 26));
  }
  static std::string all(int pieces) {
    std::string text;
    for (int i = 0; i < pieces; ++i) text += piece(i);
    return text;
  }

 private:
  int pieces_, i_ = 0;
};

struct Endpoints {
  std::atomic<int> ws_closed{0};
  std::mutex mutex;
  std::string ws_user, ws_remote;

  Router router() {
    Router r;
    r.add(http::verb::get, "/api/who", [](const RequestContext& c) {
      return json_response(http::status::ok, {{"user", c.principal ? c.principal->user : ""},
                                              {"remote", c.remote_address}});
    });
    r.add(http::verb::post, "/api/echo", [](const RequestContext& c) {
      return text_response(http::status::ok, c.request.body(), "text/plain");
    });
    r.add(http::verb::get, "/api/stream", [](const RequestContext&) {
      Response head{http::status::ok, 11};
      head.set(http::field::content_type, "text/csv");
      return Reply(std::move(head), std::make_shared<PieceStream>(40));
    });
    WsHandlers ws;
    ws.on_open = [this](std::shared_ptr<WsConnection> c, const RouteParams&) {
      {
        std::lock_guard lock{mutex};
        ws_user = c->principal() ? c->principal()->user : "";
        ws_remote = c->remote_address();
      }
      c->send_text(R"({"type":"hello"})");
    };
    ws.on_message = [](std::shared_ptr<WsConnection> c, const std::string& text) {
      c->send_text("echo " + text + " " + std::string{c->params().path_param("id")});
    };
    ws.on_close = [this](std::shared_ptr<WsConnection>) { ++ws_closed; };
    r.add_websocket("/ws/sessions/{id}", std::move(ws));
    return r;
  }
};

class HttpServerTls : public ::testing::Test {
 protected:
  void SetUp() override { pair_ = make_self_signed(dir_, "server"); }

  ServerConfig tls_config() const {
    ServerConfig config;
    config.tls_cert_file = pair_.cert;
    config.tls_key_file = pair_.key;
    return config;
  }

  // Starts a server with `config` and returns its error (the test fails if it starts).
  static engine::Error start_error(ServerConfig config) {
    Router router;
    OpenAuthenticator open;
    config.bind = "127.0.0.1";
    config.port = 0;
    HttpServer server{config, router, open};
    const auto started = server.start();
    EXPECT_FALSE(started);
    EXPECT_EQ(server.port(), 0) << "nothing may listen after a TLS error";
    return started ? engine::Error{} : started.error();
  }

  TempDir dir_;
  KeyPair pair_;
  Endpoints endpoints_;
};

TEST_F(HttpServerTls, AnswersARouteAndAStreamedRouteOverHttps) {
  Router router = endpoints_.router();
  RunningServer server{router, tls_config()};
  EXPECT_TRUE(server.server().tls());
  TlsHttpClient client{server.port(), pair_.cert};

  const auto who = client.request(http::verb::get, "/api/who");
  EXPECT_EQ(who.result(), http::status::ok);
  EXPECT_EQ(nlohmann::json::parse(who.body()),
            (nlohmann::json{{"user", "local"}, {"remote", "127.0.0.1"}}));
  const SSL* native = client.stream().native_handle();
  EXPECT_GE(SSL_version(native), TLS1_2_VERSION) << SSL_get_version(native);
  EXPECT_EQ(SSL_get_current_compression(const_cast<SSL*>(native)), nullptr);

  // The same connection, kept alive: a streamed (chunked) reply, then a plain one.
  const auto streamed = client.request(http::verb::get, "/api/stream");
  EXPECT_EQ(streamed.result(), http::status::ok);
  EXPECT_TRUE(streamed.chunked());
  EXPECT_EQ(streamed[http::field::content_type], "text/csv");
  EXPECT_EQ(streamed.body(), PieceStream::all(40));
  EXPECT_TRUE(streamed.keep_alive());
  EXPECT_EQ(client.request(http::verb::get, "/api/who").result(), http::status::ok);

  // Connection: close ends the TLS session properly (close_notify: eof, not a truncation).
  const auto last = client.request(http::verb::get, "/api/who", false);
  EXPECT_FALSE(last.keep_alive());
  EXPECT_EQ(client.read_end(), net::error::eof);
}

TEST_F(HttpServerTls, EveryResponseCarriesStrictTransportSecurity) {
  Router router = endpoints_.router();
  ServerConfig config = tls_config();
  config.body_limit = 16;
  RunningServer server{router, config};
  TlsHttpClient client{server.port(), pair_.cert};
  for (const char* target : {"/api/who", "/api/stream", "/api/nothing", "/index.html"}) {
    const auto res = client.request(http::verb::get, target);
    EXPECT_EQ(res["Strict-Transport-Security"], "max-age=31536000") << target;
    EXPECT_EQ(res["X-Content-Type-Options"], "nosniff") << target;
  }
  TlsHttpClient big{server.port(), pair_.cert};
  ASSERT_FALSE(big.connect());
  ASSERT_FALSE(big.write_raw("POST /api/echo HTTP/1.1\r\nHost: x\r\nContent-Length: 100\r\n\r\n"));
  ClientResponse refused;
  ASSERT_FALSE(big.read(refused));
  EXPECT_EQ(refused.result(), http::status::payload_too_large);
  EXPECT_EQ(refused["Strict-Transport-Security"], "max-age=31536000");
}

TEST_F(HttpServerTls, AStreamedReplyToHttp10EndsWithTheTlsSession) {
  Router router = endpoints_.router();
  RunningServer server{router, tls_config()};
  TlsHttpClient client{server.port(), pair_.cert};
  ASSERT_FALSE(client.connect());
  ASSERT_FALSE(client.write_raw("GET /api/stream HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n"));
  ClientResponse res;
  ASSERT_FALSE(client.read(res));
  EXPECT_EQ(res.version(), 10u);
  EXPECT_FALSE(res.chunked());
  EXPECT_EQ(res.body(), PieceStream::all(40));
}

TEST_F(HttpServerTls, LimitsAndExpectContinueHoldOverTls) {
  Router router = endpoints_.router();
  ServerConfig config = tls_config();
  config.body_limit = 1024;
  RunningServer server{router, config};

  TlsHttpClient big{server.port(), pair_.cert};
  ASSERT_FALSE(big.connect());
  ASSERT_FALSE(
      big.write_raw("POST /api/echo HTTP/1.1\r\nHost: x\r\nContent-Length: 10485760\r\n\r\n" +
                    std::string(4096, 'a')));
  ClientResponse refused;
  ASSERT_FALSE(big.read(refused));
  EXPECT_EQ(refused.result(), http::status::payload_too_large);
  EXPECT_EQ(nlohmann::json::parse(refused.body())["error"]["code"], "body_too_large");
  EXPECT_FALSE(refused.keep_alive());
  EXPECT_EQ(big.read_end(), net::error::eof);

  TlsHttpClient small{server.port(), pair_.cert};
  ASSERT_FALSE(small.connect());
  ASSERT_FALSE(small.write_raw(
      "POST /api/echo HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\nExpect: 100-continue\r\n\r\n"));
  ClientResponse interim;
  ASSERT_FALSE(small.read(interim));
  EXPECT_EQ(interim.result(), http::status::continue_);
  ASSERT_FALSE(small.write_raw("12345"));
  ClientResponse echoed;
  ASSERT_FALSE(small.read(echoed));
  EXPECT_EQ(echoed.body(), "12345");
}

TEST_F(HttpServerTls, UpgradesAWebSocketOverTlsAndExchangesMessages) {
  Router router = endpoints_.router();
  RunningServer server{router, tls_config()};
  TlsWsClient client{server.port(), pair_.cert};
  websocket::response_type handshake;
  ASSERT_FALSE(client.connect("/ws/sessions/7", handshake));
  EXPECT_EQ(handshake.result(), http::status::switching_protocols);
  std::string text;
  ASSERT_FALSE(client.read(text));
  EXPECT_EQ(text, R"({"type":"hello"})");
  {
    std::lock_guard lock{endpoints_.mutex};
    EXPECT_EQ(endpoints_.ws_user, "local");
    EXPECT_EQ(endpoints_.ws_remote, "127.0.0.1");
  }
  ASSERT_FALSE(client.write("pause"));
  ASSERT_FALSE(client.read(text));
  EXPECT_EQ(text, "echo pause 7");
  EXPECT_FALSE(client.close());
  EXPECT_TRUE(eventually([&] { return endpoints_.ws_closed.load() == 1; }));
}

TEST_F(HttpServerTls, PlainHttpToTheTlsPortIsDroppedAndTheServerGoesOn) {
  Router router = endpoints_.router();
  RunningServer server{router, tls_config()};
  HttpClient plain{server.port()};
  ASSERT_FALSE(plain.connect());
  ASSERT_FALSE(plain.write_raw("GET /api/who HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"));
  ClientResponse res;
  EXPECT_EQ(plain.read(res), http::error::end_of_stream)
      << "a plain request gets no answer: the connection is closed";

  HttpClient again{server.port()};
  ASSERT_FALSE(again.connect());
  ASSERT_FALSE(again.write_raw("GET /api/who HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"));
  EXPECT_TRUE(again.closed_by_server());

  // A plain WebSocket client too.
  WsClient ws{server.port()};
  EXPECT_TRUE(ws.connect("/ws/sessions/1"));

  TlsHttpClient client{server.port(), pair_.cert};
  EXPECT_EQ(client.request(http::verb::get, "/api/who").result(), http::status::ok);
}

TEST_F(HttpServerTls, AStalledHandshakeIsDroppedAfterTheReadTimeout) {
  Router router = endpoints_.router();
  ServerConfig config = tls_config();
  config.read_timeout = std::chrono::seconds{1};
  RunningServer server{router, config};

  // Nothing at all after connecting.
  HttpClient silent{server.port()};
  const auto start = std::chrono::steady_clock::now();
  ASSERT_FALSE(silent.connect());
  EXPECT_TRUE(silent.closed_by_server());
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_GE(waited, 900ms);
  EXPECT_LT(waited, 2900ms);

  // Half a TLS record header, then nothing.
  HttpClient partial{server.port()};
  ASSERT_FALSE(partial.connect());
  ASSERT_FALSE(partial.write_raw(std::string("\x16\x03\x01", 3)));
  EXPECT_TRUE(partial.closed_by_server());

  TlsHttpClient client{server.port(), pair_.cert};
  EXPECT_EQ(client.request(http::verb::get, "/api/who").result(), http::status::ok);
}

TEST_F(HttpServerTls, AClientOfferingOnlyTls11IsRefused) {
  Router router = endpoints_.router();
  RunningServer server{router, tls_config()};
  TlsHttpClient client{server.port(), pair_.cert};
  SSL* native = client.stream().native_handle();
  SSL_set_security_level(native, 0);  // OpenSSL 3 would not offer TLS 1.1 otherwise
  ASSERT_EQ(SSL_set_min_proto_version(native, TLS1_1_VERSION), 1);
  ASSERT_EQ(SSL_set_max_proto_version(native, TLS1_1_VERSION), 1);
  EXPECT_TRUE(client.connect());
}

TEST_F(HttpServerTls, StartRefusesAMissingCertificateFileNamingIt) {
  ServerConfig config = tls_config();
  config.tls_cert_file = dir_.file("nowhere.crt");
  const auto error = start_error(config);
  EXPECT_EQ(error.code, "tls_failed");
  EXPECT_EQ(error.field, "tls_cert_file");
  EXPECT_NE(error.message.find(config.tls_cert_file), std::string::npos) << error.message;
  EXPECT_NE(error.message.find("No such file or directory"), std::string::npos) << error.message;
}

TEST_F(HttpServerTls, StartRefusesAGarbageCertificateFileNamingIt) {
  ServerConfig config = tls_config();
  config.tls_cert_file = dir_.file("garbage.crt");
  std::ofstream{config.tls_cert_file} << "this is not a certificate\n";
  const auto error = start_error(config);
  EXPECT_EQ(error.field, "tls_cert_file");
  EXPECT_NE(error.message.find(config.tls_cert_file), std::string::npos) << error.message;
  EXPECT_NE(error.message.find("no PEM certificate"), std::string::npos) << error.message;

  // A key where the certificate belongs.
  config.tls_cert_file = pair_.key;
  const auto swapped = start_error(config);
  EXPECT_EQ(swapped.field, "tls_cert_file");
  EXPECT_NE(swapped.message.find(pair_.key), std::string::npos) << swapped.message;
}

TEST_F(HttpServerTls, StartRefusesAMissingOrGarbageKeyFileNamingIt) {
  ServerConfig config = tls_config();
  config.tls_key_file = dir_.file("nowhere.key");
  const auto missing = start_error(config);
  EXPECT_EQ(missing.field, "tls_key_file");
  EXPECT_NE(missing.message.find(config.tls_key_file), std::string::npos) << missing.message;

  config.tls_key_file = pair_.cert;  // a certificate where the key belongs
  const auto garbage = start_error(config);
  EXPECT_EQ(garbage.field, "tls_key_file");
  EXPECT_NE(garbage.message.find(pair_.cert), std::string::npos) << garbage.message;
  EXPECT_NE(garbage.message.find("no usable private key"), std::string::npos) << garbage.message;
}

TEST_F(HttpServerTls, StartRefusesAKeyThatDoesNotMatchTheCertificate) {
  const KeyPair other = make_self_signed(dir_, "other");
  ServerConfig config = tls_config();
  config.tls_key_file = other.key;
  const auto error = start_error(config);
  EXPECT_EQ(error.code, "tls_failed");
  EXPECT_EQ(error.field, "tls_key_file");
  EXPECT_NE(error.message.find(other.key), std::string::npos) << error.message;
  EXPECT_NE(error.message.find("does not match the certificate in " + pair_.cert),
            std::string::npos)
      << error.message;
}

TEST_F(HttpServerTls, StartRefusesAnEncryptedKeyWithoutAskingForItsPassphrase) {
  const KeyPair locked = make_self_signed(dir_, "locked", "secret passphrase");
  ServerConfig config;
  config.tls_cert_file = locked.cert;
  config.tls_key_file = locked.key;
  const auto error = start_error(config);
  EXPECT_EQ(error.field, "tls_key_file");
  EXPECT_NE(error.message.find(locked.key), std::string::npos) << error.message;
  EXPECT_NE(error.message.find("is encrypted"), std::string::npos) << error.message;
}

TEST_F(HttpServerTls, StartRefusesACertificateWithoutAKeyAndTheOtherWayRound) {
  ServerConfig cert_only;
  cert_only.tls_cert_file = pair_.cert;
  const auto no_key = start_error(cert_only);
  EXPECT_EQ(no_key.field, "tls_key_file");
  EXPECT_NE(no_key.message.find("tls_key_file"), std::string::npos) << no_key.message;

  ServerConfig key_only;
  key_only.tls_key_file = pair_.key;
  const auto no_cert = start_error(key_only);
  EXPECT_EQ(no_cert.field, "tls_cert_file");
  EXPECT_NE(no_cert.message.find("tls_cert_file"), std::string::npos) << no_cert.message;
}

TEST_F(HttpServerTls, APlainServerStaysPlain) {
  Router router = endpoints_.router();
  RunningServer server{router};
  EXPECT_FALSE(server.server().tls());
  HttpClient plain{server.port()};
  const auto who = plain.request(http::verb::get, "/api/who");
  EXPECT_EQ(who.result(), http::status::ok);
  EXPECT_EQ(who.find("Strict-Transport-Security"), who.end()) << "HSTS only over TLS";
  TlsHttpClient tls{server.port(), pair_.cert};
  EXPECT_TRUE(tls.connect()) << "a TLS handshake with a plain server must fail";
}

}  // namespace
}  // namespace bead::server
