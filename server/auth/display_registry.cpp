#include "server/auth/display_registry.hpp"

#include <sodium.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <utility>

#include "db/clock.hpp"

namespace bead::server {

namespace {

std::string display_hex(const unsigned char* bytes, std::size_t n) {
  std::string hex(2 * n + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), bytes, n);
  hex.pop_back();  // the terminating NUL
  return hex;
}

template <std::size_t N>
std::string random_display_hex() {
  std::array<unsigned char, N> bytes{};
  randombytes_buf(bytes.data(), bytes.size());
  std::string hex = display_hex(bytes.data(), bytes.size());
  sodium_memzero(bytes.data(), bytes.size());
  return hex;
}

std::string display_token_hash(std::string_view token) {
  std::array<unsigned char, crypto_hash_sha256_BYTES> digest{};
  crypto_hash_sha256(digest.data(), reinterpret_cast<const unsigned char*>(token.data()),
                     token.size());
  return display_hex(digest.data(), digest.size());
}

std::string random_display_code() {
  std::string code;
  for (std::size_t i = 0; i < kDisplayCodeLength; ++i)
    code += kDisplayCodeAlphabet[randombytes_uniform(
        static_cast<std::uint32_t>(kDisplayCodeAlphabet.size()))];
  return code;
}

std::string iso_of(DisplayRegistry::Clock::time_point t) {
  return db::format_utc_iso8601(t);
}

// A name received from a client, in short (docs/api.md "Errors").
std::string quoted_display_id(std::string_view id) {
  constexpr std::size_t kShown = 40;
  if (id.size() <= kShown) return "'" + std::string(id) + "'";
  return "'" + std::string(id.substr(0, kShown)) + "…'";
}

}  // namespace

DisplayRegistry::DisplayRegistry(DisplayConfig config) : config_(std::move(config)) {
  // Idempotent and thread-safe; AuthService::open has usually done it already. Without it
  // randombytes would still work (it initialises itself), so a failure is not fatal here.
  if (sodium_init() < 0) return;
}

bool DisplayRegistry::is_display_token(std::string_view token) {
  return token.size() > kDisplayTokenPrefix.size() &&
         token.substr(0, kDisplayTokenPrefix.size()) == kDisplayTokenPrefix;
}

bool DisplayRegistry::is_code_text(std::string_view code) {
  if (code.size() != kDisplayCodeLength) return false;
  return std::all_of(code.begin(), code.end(), [](char c) {
    const char upper = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return kDisplayCodeAlphabet.find(upper) != std::string_view::npos;
  });
}

std::string DisplayRegistry::normalise_code(std::string_view code) {
  std::string upper(code);
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return upper;
}

DisplayRegistry::Clock::time_point DisplayRegistry::now() const {
  return config_.clock ? config_.clock() : Clock::now();
}

bool DisplayRegistry::usable(const Entry& entry, Clock::time_point at) const {
  return !entry.revoked && !entry.ended && at < entry.expires_at;
}

DisplayListing DisplayRegistry::listing(const Entry& entry, Clock::time_point at) const {
  DisplayListing l;
  l.id = entry.id;
  l.session_id = entry.session_id;
  l.created_at = iso_of(entry.created_at);
  l.expires_at = iso_of(entry.expires_at);
  l.active = usable(entry, at);
  l.revoked = entry.revoked;
  l.code_used = entry.code.empty();
  l.connected = entry.connections > 0;
  return l;
}

void DisplayRegistry::retire_locked(Entry& entry) {
  for (const auto& hash : entry.token_hashes) by_token_hash_.erase(hash);
  entry.token_hashes.clear();
  if (!entry.code.empty()) {
    by_code_.erase(entry.code);
    entry.code.clear();
  }
}

void DisplayRegistry::prune_locked(Clock::time_point at) {
  for (auto it = by_code_.begin(); it != by_code_.end();) {
    auto entry = by_id_.find(it->second);
    if (entry == by_id_.end() || at >= entry->second.code_expires_at) {
      if (entry != by_id_.end()) entry->second.code.clear();
      it = by_code_.erase(it);
    } else {
      ++it;
    }
  }
  for (auto session = by_session_.begin(); session != by_session_.end();) {
    auto& ids = session->second;
    std::size_t ended = 0;
    for (const auto& id : ids) ended += usable(by_id_.at(id), at) ? 0 : 1;
    // Oldest first: an expired display goes, and ended ones beyond what a list keeps.
    for (auto id = ids.begin(); id != ids.end();) {
      Entry& entry = by_id_.at(*id);
      const bool expired = at >= entry.expires_at;
      const bool surplus = !usable(entry, at) && ended > config_.ended_kept_per_session;
      if (expired || surplus) {
        if (!usable(entry, at)) --ended;
        retire_locked(entry);
        by_id_.erase(*id);
        id = ids.erase(id);
      } else {
        ++id;
      }
    }
    session = ids.empty() ? by_session_.erase(session) : std::next(session);
  }
}

engine::Result<IssuedDisplay> DisplayRegistry::issue(std::int64_t session_id) {
  const auto at = now();
  std::lock_guard lock(mutex_);
  prune_locked(at);
  const auto& ids = by_session_[session_id];
  const auto in_use = std::count_if(
      ids.begin(), ids.end(), [&](const std::string& id) { return usable(by_id_.at(id), at); });
  if (static_cast<std::size_t>(in_use) >= config_.max_per_session) {
    if (ids.empty()) by_session_.erase(session_id);
    return engine::Error{engine::ErrorCode::conflict,
                         "session " + std::to_string(session_id) + " has " +
                             std::to_string(in_use) +
                             " patient screens already, the most at once; revoke one first",
                         ""};
  }
  Entry entry;
  do {
    entry.id = random_display_hex<8>();
  } while (by_id_.count(entry.id) != 0);
  do {
    entry.code = random_display_code();
  } while (by_code_.count(entry.code) != 0);
  const std::string token = std::string(kDisplayTokenPrefix) + random_display_hex<32>();
  entry.session_id = session_id;
  entry.token_hashes.push_back(display_token_hash(token));
  entry.created_at = at;
  entry.expires_at = at + config_.lifetime;
  entry.code_expires_at = std::min(at + config_.code_ttl, entry.expires_at);

  IssuedDisplay issued;
  issued.id = entry.id;
  issued.session_id = session_id;
  issued.token = token;
  issued.code = entry.code;
  issued.created_at = iso_of(entry.created_at);
  issued.expires_at = iso_of(entry.expires_at);
  issued.code_expires_at = iso_of(entry.code_expires_at);

  by_token_hash_[entry.token_hashes.front()] = entry.id;
  by_code_[entry.code] = entry.id;
  by_session_[session_id].push_back(entry.id);
  const std::string id = entry.id;
  by_id_.emplace(id, std::move(entry));
  return issued;
}

std::optional<ExchangedDisplay> DisplayRegistry::exchange(std::string_view code) {
  const std::string wanted = normalise_code(code);
  const auto at = now();
  std::lock_guard lock(mutex_);
  const auto found = by_code_.find(wanted);
  if (found == by_code_.end()) return std::nullopt;
  auto entry_it = by_id_.find(found->second);
  by_code_.erase(found);  // single use, whatever follows
  if (entry_it == by_id_.end()) return std::nullopt;
  Entry& entry = entry_it->second;
  entry.code.clear();
  if (!usable(entry, at) || at >= entry.code_expires_at) return std::nullopt;
  ExchangedDisplay exchanged;
  exchanged.id = entry.id;
  exchanged.session_id = entry.session_id;
  exchanged.token = std::string(kDisplayTokenPrefix) + random_display_hex<32>();
  exchanged.expires_at = iso_of(entry.expires_at);
  exchanged.max_age_s = std::max<std::int64_t>(
      1, std::chrono::floor<std::chrono::seconds>(entry.expires_at - at).count());
  const std::string hash = display_token_hash(exchanged.token);
  entry.token_hashes.push_back(hash);
  by_token_hash_[hash] = entry.id;
  return exchanged;
}

std::optional<DisplayIdentity> DisplayRegistry::authenticate(std::string_view token) const {
  if (!is_display_token(token)) return std::nullopt;
  const std::string hash = display_token_hash(token);
  const auto at = now();
  std::lock_guard lock(mutex_);
  const auto found = by_token_hash_.find(hash);
  if (found == by_token_hash_.end()) return std::nullopt;
  const auto entry = by_id_.find(found->second);
  if (entry == by_id_.end() || !usable(entry->second, at)) return std::nullopt;
  return DisplayIdentity{entry->second.id, entry->second.session_id};
}

bool DisplayRegistry::valid(std::string_view display_id) const {
  const auto at = now();
  std::lock_guard lock(mutex_);
  const auto entry = by_id_.find(std::string(display_id));
  return entry != by_id_.end() && usable(entry->second, at);
}

std::vector<DisplayListing> DisplayRegistry::list(std::int64_t session_id) const {
  const auto at = now();
  std::lock_guard lock(mutex_);
  std::vector<DisplayListing> out;
  const auto ids = by_session_.find(session_id);
  if (ids == by_session_.end()) return out;
  for (const auto& id : ids->second) out.push_back(listing(by_id_.at(id), at));
  return out;
}

engine::Result<DisplayListing> DisplayRegistry::revoke(std::int64_t session_id,
                                                       std::string_view display_id) {
  const auto at = now();
  std::vector<std::pair<std::string, std::int64_t>> ended;
  DisplayListing answer;
  {
    std::lock_guard lock(mutex_);
    const auto found = by_id_.find(std::string(display_id));
    if (found == by_id_.end() || found->second.session_id != session_id) {
      return engine::Error{engine::ErrorCode::not_found,
                           "session " + std::to_string(session_id) + " has no patient screen " +
                               quoted_display_id(display_id),
                           "display_id"};
    }
    Entry& entry = found->second;
    if (!entry.revoked) {
      const bool was_usable = usable(entry, at);
      entry.revoked = true;
      retire_locked(entry);
      if (was_usable) ended.emplace_back(entry.id, entry.session_id);
    }
    answer = listing(entry, at);
    if (!ended.empty()) generation_.fetch_add(1, std::memory_order_acq_rel);
  }
  notify(ended);
  return answer;
}

void DisplayRegistry::end_session(std::int64_t session_id) {
  const auto at = now();
  std::vector<std::pair<std::string, std::int64_t>> ended;
  {
    std::lock_guard lock(mutex_);
    const auto ids = by_session_.find(session_id);
    if (ids == by_session_.end()) return;
    for (const auto& id : ids->second) {
      Entry& entry = by_id_.at(id);
      if (entry.ended) continue;
      const bool was_usable = usable(entry, at);
      entry.ended = true;
      retire_locked(entry);
      if (was_usable) ended.emplace_back(entry.id, entry.session_id);
    }
    if (!ended.empty()) generation_.fetch_add(1, std::memory_order_acq_rel);
  }
  notify(ended);
}

void DisplayRegistry::connection_opened(std::string_view display_id) {
  std::lock_guard lock(mutex_);
  if (auto entry = by_id_.find(std::string(display_id)); entry != by_id_.end())
    ++entry->second.connections;
}

void DisplayRegistry::connection_closed(std::string_view display_id) {
  std::lock_guard lock(mutex_);
  if (auto entry = by_id_.find(std::string(display_id));
      entry != by_id_.end() && entry->second.connections > 0)
    --entry->second.connections;
}

void DisplayRegistry::notify(const std::vector<std::pair<std::string, std::int64_t>>& ended) {
  if (!on_end_) return;
  for (const auto& [id, session_id] : ended) on_end_(id, session_id);
}

Principal display_principal(const DisplayIdentity& display) {
  Principal p;
  p.user = "display:" + display.id;
  p.role = "display";
  p.user_id = 0;
  p.display_session_id = display.session_id;
  p.display_id = display.id;
  return p;
}

}  // namespace bead::server
