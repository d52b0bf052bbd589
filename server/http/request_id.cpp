#include "server/http/request_id.hpp"

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <random>

namespace bead::server {

namespace {

std::uint32_t process_prefix() {
  static const std::uint32_t prefix = [] {
    std::random_device device;
    return static_cast<std::uint32_t>(device());
  }();
  return prefix;
}

}  // namespace

std::string next_request_id() {
  static std::atomic<std::uint64_t> counter{0};
  const std::uint64_t n = counter.fetch_add(1, std::memory_order_relaxed) + 1;
  char text[32];
  std::snprintf(text, sizeof text, "%08x-%06llx", static_cast<unsigned>(process_prefix()),
                static_cast<unsigned long long>(n));
  return text;
}

}  // namespace bead::server
