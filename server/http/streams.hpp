// The two kinds of connection stream the server speaks: plain TCP and TLS over TCP (Asio SSL
// over OpenSSL). Sessions are templates on one of them; every timeout is on the TCP layer
// (beast::get_lowest_layer).
#pragma once

#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/ssl/ssl_stream.hpp>

namespace bead::server {

using PlainStream = boost::beast::tcp_stream;
using TlsStream = boost::beast::ssl_stream<boost::beast::tcp_stream>;

}  // namespace bead::server
