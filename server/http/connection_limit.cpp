#include "server/http/connection_limit.hpp"

#include <utility>

namespace bead::server {

struct ConnectionLimit::Counts {
  explicit Counts(std::size_t limit) : per_client(limit) {}
  const std::size_t per_client;
  mutable std::mutex mutex;                              // guards the members below
  std::map<boost::asio::ip::address, std::size_t> open;  // no entry: none open
  std::uint64_t refused = 0;
};

ConnectionLimit::ConnectionLimit(std::size_t per_client)
    : counts_(std::make_shared<Counts>(per_client)) {}

std::optional<ConnectionSlot> ConnectionLimit::acquire(const boost::asio::ip::address& address) {
  {
    std::lock_guard lock{counts_->mutex};
    std::size_t& open = counts_->open[address];
    if (counts_->per_client != 0 && open >= counts_->per_client) {
      ++counts_->refused;
      return std::nullopt;  // open > 0 here: the entry was there before
    }
    ++open;
  }
  return ConnectionSlot{counts_, address};
}

std::size_t ConnectionLimit::open(const boost::asio::ip::address& address) const {
  std::lock_guard lock{counts_->mutex};
  const auto it = counts_->open.find(address);
  return it == counts_->open.end() ? 0 : it->second;
}

std::uint64_t ConnectionLimit::refused() const {
  std::lock_guard lock{counts_->mutex};
  return counts_->refused;
}

ConnectionSlot::ConnectionSlot(std::shared_ptr<ConnectionLimit::Counts> counts,
                               boost::asio::ip::address address)
    : counts_(std::move(counts)), address_(std::move(address)) {}

ConnectionSlot::ConnectionSlot(ConnectionSlot&& other) noexcept
    : counts_(std::move(other.counts_)), address_(other.address_) {}

ConnectionSlot& ConnectionSlot::operator=(ConnectionSlot&& other) noexcept {
  if (this != &other) {
    reset();
    counts_ = std::move(other.counts_);
    address_ = other.address_;
  }
  return *this;
}

void ConnectionSlot::reset() {
  if (!counts_) return;
  {
    std::lock_guard lock{counts_->mutex};
    const auto it = counts_->open.find(address_);
    if (it != counts_->open.end() && --it->second == 0) counts_->open.erase(it);
  }
  counts_.reset();
}

}  // namespace bead::server
