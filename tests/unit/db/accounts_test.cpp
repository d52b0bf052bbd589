#include "db/accounts.hpp"

#include <gtest/gtest.h>
#include <sodium.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "db/clock.hpp"
#include "db/statement.hpp"
#include "db/store.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using testing::TempDir;

constexpr const char* kPassword = "correct horse battery";

class AccountsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto opened = AccountStore::open(dir_.file("bead.db"));
    ASSERT_TRUE(opened.ok()) << opened.error().message;
    store_.emplace(std::move(opened.value()));
  }

  AccountStore& store() { return *store_; }
  Connection& sql() { return store_->database().connection(); }

  UserRecord user(const std::string& name, const std::string& role = "therapist") {
    auto created = store().create_user(name, role, kPassword);
    EXPECT_TRUE(created.ok()) << created.error().message;
    return created.ok() ? created.value() : UserRecord{};
  }

  std::int64_t query(const std::string& sql_text) {
    auto n = sql().query_int64(sql_text);
    EXPECT_TRUE(n.ok()) << sql_text << ": " << n.error().message;
    return n.ok() ? *n : -1;
  }

  std::string text(const std::string& sql_text) {
    auto stmt = sql().prepare(sql_text);
    EXPECT_TRUE(stmt.ok()) << sql_text;
    auto row = stmt->step();
    EXPECT_TRUE(row.ok() && *row) << sql_text;
    return stmt->column_text(0);
  }

  // Moves a column of every token of the database `seconds` into the past.
  void age_tokens(const std::string& column, int seconds) {
    const std::string past =
        format_utc_iso8601(std::chrono::system_clock::now() - std::chrono::seconds(seconds));
    ASSERT_TRUE(sql().exec("UPDATE auth_tokens SET " + column + " = '" + past + "'").ok());
  }

  bool authenticates(const std::string& token, const TokenPolicy& policy = {}) {
    auto who = store().authenticate_token(token, policy);
    EXPECT_TRUE(who.ok()) << who.error().message;
    return who.ok() && who->has_value();
  }

  TempDir dir_;
  std::optional<AccountStore> store_;
};

// ---- users --------------------------------------------------------------------------------

TEST_F(AccountsTest, CreatesAndReadsUsers) {
  EXPECT_EQ(*store().count_users(), 0);
  const UserRecord alice = user("alice");
  EXPECT_GT(alice.id, 0);
  EXPECT_EQ(alice.username, "alice");
  EXPECT_EQ(alice.role, "therapist");
  EXPECT_FALSE(alice.disabled);
  EXPECT_EQ(alice.created_at.size(), 20u);
  EXPECT_EQ(alice.password_changed_at, alice.created_at);
  const UserRecord root = user("root-1.x_y", "admin");

  auto got = store().get_user("alice");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->id, alice.id);
  EXPECT_EQ(got->created_at, alice.created_at);
  auto list = store().list_users();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[0].username, "alice");
  EXPECT_EQ((*list)[1].username, "root-1.x_y");
  EXPECT_EQ((*list)[1].role, "admin");
  EXPECT_EQ(*store().count_users(), 2);

  auto missing = store().get_user("bob");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, "not_found");
  EXPECT_EQ(missing.error().field, "username");
}

TEST_F(AccountsTest, PasswordsAreStoredAsArgon2idHashes) {
  user("alice");
  const std::string hash = text("SELECT password_hash FROM users WHERE username = 'alice'");
  EXPECT_EQ(hash.rfind("$argon2id$", 0), 0u) << hash;
  EXPECT_NE(hash.find("m=65536,t=2"), std::string::npos) << hash;  // at least interactive
  EXPECT_EQ(hash.find(kPassword), std::string::npos);
  // The same password twice: different salts.
  user("bob");
  EXPECT_NE(text("SELECT password_hash FROM users WHERE username = 'bob'"), hash);
}

TEST_F(AccountsTest, ADuplicateUsernameIsAConflict) {
  user("alice");
  auto again = store().create_user("alice", "admin", kPassword);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().code, "conflict");
  EXPECT_EQ(again.error().field, "username");
  EXPECT_NE(again.error().message.find("alice"), std::string::npos);
  EXPECT_EQ(*store().count_users(), 1);
}

TEST_F(AccountsTest, BadFieldsAreRefusedNamingTheField) {
  const std::string long_name(65, 'a');
  for (const std::string& name :
       {std::string(), long_name, std::string("Alice"), std::string("al ice"),
        std::string("-alice"), std::string(".alice"), std::string("al/ice"),
        std::string("al\xC3\xA9"), std::string("a\0b", 3)}) {
    auto made = store().create_user(name, "therapist", kPassword);
    ASSERT_FALSE(made.ok()) << name;
    EXPECT_EQ(made.error().code, "invalid_field") << name;
    EXPECT_EQ(made.error().field, "username") << name;
  }
  EXPECT_TRUE(store().create_user(std::string(64, 'a'), "therapist", kPassword).ok());
  EXPECT_TRUE(store().create_user("7", "therapist", kPassword).ok());

  for (const char* role : {"", "Admin", "root", "therapist "}) {
    auto made = store().create_user("carol", role, kPassword);
    ASSERT_FALSE(made.ok()) << role;
    EXPECT_EQ(made.error().code, "invalid_field");
    EXPECT_EQ(made.error().field, "role");
  }
  for (const std::string& password :
       {std::string(), std::string(11, 'x'), std::string(kMaxPasswordBytes + 1, 'x')}) {
    auto made = store().create_user("carol", "therapist", password);
    ASSERT_FALSE(made.ok()) << password.size();
    EXPECT_EQ(made.error().code, "invalid_field");
    EXPECT_EQ(made.error().field, "password");
    EXPECT_NE(made.error().message.find("12"), std::string::npos) << made.error().message;
  }
  EXPECT_EQ(*store().count_users(), 2);
  EXPECT_TRUE(store().create_user("carol", "therapist", std::string(12, 'x')).ok());
  // The schema refuses what the store would, if anything went around it.
  EXPECT_FALSE(sql()
                   .exec("INSERT INTO users (username, role, password_hash) "
                         "VALUES ('dave', 'root', '$argon2id$x')")
                   .ok());
  EXPECT_FALSE(sql()
                   .exec("INSERT INTO users (username, role, password_hash) "
                         "VALUES ('dave', 'admin', 'plain text')")
                   .ok());
}

TEST_F(AccountsTest, VerifyPasswordGivesOneAnswerForEveryFailure) {
  const UserRecord alice = user("alice");
  user("bob");
  ASSERT_TRUE(store().disable_user("bob").ok());

  auto ok = store().verify_password("alice", kPassword);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok->id, alice.id);
  EXPECT_EQ(ok->role, "therapist");

  const auto wrong = store().verify_password("alice", "correct horse battery!");
  const auto unknown = store().verify_password("nobody", kPassword);
  const auto disabled = store().verify_password("bob", kPassword);
  const auto empty = store().verify_password("", "");
  for (const auto* r : {&wrong, &unknown, &disabled, &empty}) {
    ASSERT_FALSE(r->ok());
    EXPECT_EQ(r->error().code, "unauthorized");
    EXPECT_EQ(r->error().message, wrong.error().message);
    EXPECT_EQ(r->error().field, "");
  }
}

TEST_F(AccountsTest, AnUnknownUsernameTakesAsLongAsAWrongPassword) {
  user("alice");
  (void)store().verify_password("nobody", "warm up the dummy hash");
  using Steady = std::chrono::steady_clock;
  auto time = [&](const char* name) {
    const auto t0 = Steady::now();
    (void)store().verify_password(name, "wrong password here");
    return std::chrono::duration<double>(Steady::now() - t0).count();
  };
  double known = 1e9;
  double unknown = 1e9;
  for (int i = 0; i < 3; ++i) {
    known = std::min(known, time("alice"));
    unknown = std::min(unknown, time("nobody"));
  }
  EXPECT_GT(unknown, known / 3) << "known " << known << " s, unknown " << unknown << " s";
  EXPECT_LT(unknown, known * 3) << "known " << known << " s, unknown " << unknown << " s";
}

TEST_F(AccountsTest, AWeakerStoredHashIsReplacedAtTheNextLogin) {
  user("alice");
  // A hash with 1 pass and 8 MiB, as an older build might have made.
  std::array<char, crypto_pwhash_argon2id_STRBYTES> weak{};
  ASSERT_EQ(crypto_pwhash_argon2id_str(weak.data(), kPassword, std::strlen(kPassword), 1, 8 << 20),
            0);
  auto stmt = sql().prepare("UPDATE users SET password_hash = ?1 WHERE username = 'alice'");
  stmt->bind_text(1, weak.data());
  ASSERT_TRUE(stmt->run().ok());
  ASSERT_TRUE(store().verify_password("alice", kPassword).ok());
  const std::string hash = text("SELECT password_hash FROM users WHERE username = 'alice'");
  EXPECT_NE(hash, std::string(weak.data()));
  EXPECT_NE(hash.find("m=65536,t=2"), std::string::npos) << hash;
  EXPECT_TRUE(store().verify_password("alice", kPassword).ok());
}

TEST_F(AccountsTest, SetPasswordChangesTheHashAndRevokesTokens) {
  const UserRecord alice = user("alice");
  const UserRecord bob = user("bob");
  auto t1 = store().issue_token(alice.id);
  auto t2 = store().issue_token(alice.id);
  auto other = store().issue_token(bob.id);
  ASSERT_TRUE(t1.ok() && t2.ok() && other.ok());
  ASSERT_TRUE(authenticates(t1->token));

  ASSERT_TRUE(store().set_password("alice", "a new password of mine").ok());
  EXPECT_FALSE(store().verify_password("alice", kPassword).ok());
  EXPECT_TRUE(store().verify_password("alice", "a new password of mine").ok());
  EXPECT_FALSE(authenticates(t1->token));
  EXPECT_FALSE(authenticates(t2->token));
  EXPECT_TRUE(authenticates(other->token));  // other users keep theirs
  EXPECT_GE(store().get_user("alice")->password_changed_at, alice.password_changed_at);

  auto short_one = store().set_password("alice", "short");
  ASSERT_FALSE(short_one.ok());
  EXPECT_EQ(short_one.error().field, "password");
  auto missing = store().set_password("nobody", "a new password of mine");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, "not_found");
  EXPECT_EQ(missing.error().field, "username");
}

TEST_F(AccountsTest, DisableRevokesTokensAndRefusesLogins) {
  const UserRecord alice = user("alice");
  auto token = store().issue_token(alice.id);
  ASSERT_TRUE(token.ok());
  ASSERT_TRUE(store().disable_user("alice").ok());
  EXPECT_TRUE(store().get_user("alice")->disabled);
  EXPECT_FALSE(authenticates(token->token));
  EXPECT_EQ(store().verify_password("alice", kPassword).error().code, "unauthorized");
  auto refused = store().issue_token(alice.id);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "unauthorized");
  EXPECT_TRUE(store().disable_user("alice").ok());  // again: nothing changes
  EXPECT_EQ(store().disable_user("nobody").error().code, "not_found");
}

// ---- tokens -------------------------------------------------------------------------------

TEST_F(AccountsTest, TokensAre256RandomBitsStoredOnlyAsTheirHash) {
  const UserRecord alice = user("alice");
  auto issued = store().issue_token(alice.id);
  ASSERT_TRUE(issued.ok()) << issued.error().message;
  const std::string& token = issued->token;
  ASSERT_EQ(token.size(), 64u);
  for (char c : token) EXPECT_TRUE((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f')) << token;
  EXPECT_EQ(issued->user.id, alice.id);
  EXPECT_EQ(issued->expires_at.size(), 20u);
  EXPECT_GT(issued->expires_at, utc_now_iso8601());

  // Neither the token nor any part of it is in the table: only its SHA-256.
  std::array<unsigned char, crypto_hash_sha256_BYTES> digest{};
  crypto_hash_sha256(digest.data(), reinterpret_cast<const unsigned char*>(token.data()),
                     token.size());
  std::array<char, 2 * crypto_hash_sha256_BYTES + 1> hex{};
  sodium_bin2hex(hex.data(), hex.size(), digest.data(), digest.size());
  EXPECT_EQ(text("SELECT token_hash FROM auth_tokens"), std::string(hex.data()));
  auto stmt = sql().prepare(
      "SELECT count(*) FROM auth_tokens WHERE instr(token_hash || created_at || last_used_at || "
      "coalesce(revoked_at, ''), ?1) > 0");
  stmt->bind_text(1, token.substr(0, 16));
  ASSERT_TRUE(*stmt->step());
  EXPECT_EQ(stmt->column_int64(0), 0);

  std::set<std::string> seen = {token};
  for (int i = 0; i < 20; ++i) seen.insert(store().issue_token(alice.id)->token);
  EXPECT_EQ(seen.size(), 21u);
}

TEST_F(AccountsTest, AValidTokenAuthenticatesItsUser) {
  const UserRecord alice = user("alice", "admin");
  auto issued = store().issue_token(alice.id);
  auto who = store().authenticate_token(issued->token);
  ASSERT_TRUE(who.ok()) << who.error().message;
  ASSERT_TRUE(who->has_value());
  EXPECT_EQ((*who)->id, alice.id);
  EXPECT_EQ((*who)->username, "alice");
  EXPECT_EQ((*who)->role, "admin");

  std::string flipped = issued->token;
  flipped[10] = flipped[10] == 'a' ? 'b' : 'a';
  for (const std::string& bad :
       {flipped, std::string(), issued->token.substr(1), issued->token + "0", std::string(64, 'A'),
        std::string(64, 'g'), std::string("' OR 1=1 --")}) {
    EXPECT_FALSE(authenticates(bad)) << bad;
  }
  auto unknown_user = store().issue_token(alice.id + 100);
  ASSERT_FALSE(unknown_user.ok());
  EXPECT_EQ(unknown_user.error().code, "not_found");
}

TEST_F(AccountsTest, ATokenExpiresWhenIdle) {
  const UserRecord alice = user("alice");
  const TokenPolicy policy{600, 3600};
  const auto before = std::chrono::system_clock::now();
  auto issued = store().issue_token(alice.id, policy);
  const auto after = std::chrono::system_clock::now();
  // The idle expiry, the earlier one.
  EXPECT_GE(issued->expires_at, format_utc_iso8601(before + std::chrono::seconds(600)));
  EXPECT_LE(issued->expires_at, format_utc_iso8601(after + std::chrono::seconds(600)));
  age_tokens("last_used_at", 590);
  EXPECT_TRUE(authenticates(issued->token, policy));  // and renewed: used just now
  age_tokens("created_at", 1000);
  EXPECT_TRUE(authenticates(issued->token, policy));
  age_tokens("last_used_at", 601);
  EXPECT_FALSE(authenticates(issued->token, policy));
}

TEST_F(AccountsTest, UseRenewsTheIdleExpiryAtMostOnceAMinute) {
  const UserRecord alice = user("alice");
  auto issued = store().issue_token(alice.id);
  age_tokens("last_used_at", 30);
  const std::string before = text("SELECT last_used_at FROM auth_tokens");
  EXPECT_TRUE(authenticates(issued->token));
  EXPECT_EQ(text("SELECT last_used_at FROM auth_tokens"), before);  // not written yet
  age_tokens("last_used_at", 61);
  EXPECT_TRUE(authenticates(issued->token));
  EXPECT_GT(text("SELECT last_used_at FROM auth_tokens"), before);
}

TEST_F(AccountsTest, ATokenExpiresAfterTheAbsoluteTimeWhateverTheUse) {
  const UserRecord alice = user("alice");
  const TokenPolicy policy{600, 3600};
  auto issued = store().issue_token(alice.id, policy);
  age_tokens("created_at", 3590);
  EXPECT_TRUE(authenticates(issued->token, policy));
  age_tokens("created_at", 3601);
  EXPECT_FALSE(authenticates(issued->token, policy));
  // The policy is the caller's: a longer one accepts it again (nothing was deleted).
  EXPECT_TRUE(authenticates(issued->token, TokenPolicy{600, 7200}));
  // A new login removes the user's tokens past the absolute expiry.
  ASSERT_TRUE(store().issue_token(alice.id, policy).ok());
  EXPECT_EQ(query("SELECT count(*) FROM auth_tokens"), 1);
  EXPECT_FALSE(authenticates(issued->token, TokenPolicy{600, 7200}));
}

TEST_F(AccountsTest, ATokenExpiresInRealTimeToo) {
  const UserRecord alice = user("alice");
  const TokenPolicy policy{1, 60};
  auto issued = store().issue_token(alice.id, policy);
  // expires_at is the earlier expiry: the idle one.
  EXPECT_LE(issued->expires_at,
            format_utc_iso8601(std::chrono::system_clock::now() + std::chrono::seconds(1)));
  std::this_thread::sleep_for(std::chrono::milliseconds(2100));
  EXPECT_FALSE(authenticates(issued->token, policy));
}

TEST_F(AccountsTest, RevokedTokensAreRefused) {
  const UserRecord alice = user("alice");
  auto a = store().issue_token(alice.id);
  auto b = store().issue_token(alice.id);
  ASSERT_TRUE(store().revoke_token(a->token).ok());
  EXPECT_FALSE(authenticates(a->token));
  EXPECT_TRUE(authenticates(b->token));
  EXPECT_TRUE(store().revoke_token(a->token).ok());              // again
  EXPECT_TRUE(store().revoke_token(std::string(64, '0')).ok());  // unknown
  EXPECT_TRUE(store().revoke_token("not a token").ok());
  EXPECT_EQ(query("SELECT count(*) FROM auth_tokens WHERE revoked_at IS NOT NULL"), 1);
}

// ---- audit log ----------------------------------------------------------------------------

TEST_F(AccountsTest, AuditEntriesListNewestFirst) {
  const UserRecord alice = user("alice");
  for (int i = 0; i < 5; ++i) {
    AuditEntry e;
    e.user_id = i == 0 ? std::nullopt : std::optional<std::int64_t>(alice.id);
    e.username = i == 0 ? "mallory" : "alice";
    e.action = i == 0 ? "login_failed" : "read";
    e.resource = "/api/patients/" + std::to_string(i);
    e.remote_address = "127.0.0.1";
    e.status = i == 0 ? 401 : 200;
    ASSERT_TRUE(store().append_audit(e).ok());
  }
  auto all = store().list_audit(100);
  ASSERT_TRUE(all.ok()) << all.error().message;
  ASSERT_EQ(all->size(), 5u);
  for (std::size_t i = 0; i + 1 < all->size(); ++i) EXPECT_GT((*all)[i].id, (*all)[i + 1].id);
  const AuditEntry& first = all->back();
  EXPECT_EQ(first.user_id, std::nullopt);
  EXPECT_EQ(first.username, "mallory");
  EXPECT_EQ(first.action, "login_failed");
  EXPECT_EQ(first.resource, "/api/patients/0");
  EXPECT_EQ(first.remote_address, "127.0.0.1");
  EXPECT_EQ(first.status, 401);
  EXPECT_EQ(first.at.size(), 20u);
  EXPECT_EQ(all->front().user_id, alice.id);
  EXPECT_EQ(all->front().resource, "/api/patients/4");

  auto page = store().list_audit(2);
  ASSERT_EQ(page->size(), 2u);
  EXPECT_EQ((*page)[0].id, (*all)[0].id);
  auto next = store().list_audit(2, page->back().id);
  ASSERT_EQ(next->size(), 2u);
  EXPECT_EQ((*next)[0].id, (*all)[2].id);
  EXPECT_EQ((*next)[1].id, (*all)[3].id);
  EXPECT_EQ(store().list_audit(10, (*all)[4].id)->size(), 0u);

  for (int bad : {0, -1, 1001}) {
    auto refused = store().list_audit(bad);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().field, "limit");
  }
  AuditEntry no_action;
  EXPECT_EQ(store().append_audit(no_action).error().field, "action");
}

TEST_F(AccountsTest, AuditStringsAreKeptValidUtf8AndBounded) {
  AuditEntry e;
  e.username = std::string("caf\xC3\xA9 \xFF\xC3", 8);  // a valid é, then two bad bytes
  e.action = "login_failed";
  e.resource = std::string(5000, 'r');
  e.remote_address = "::1";
  ASSERT_TRUE(store().append_audit(e).ok());
  auto got = store().list_audit(1);
  ASSERT_EQ(got->size(), 1u);
  EXPECT_EQ((*got)[0].username, "caf\xC3\xA9 \xEF\xBF\xBD\xEF\xBF\xBD");
  EXPECT_EQ((*got)[0].resource.size(), 2048u);
  EXPECT_EQ((*got)[0].remote_address, "::1");
}

TEST_F(AccountsTest, TheAuditLogIsAppendOnly) {
  AuditEntry e;
  e.username = "alice";
  e.action = "login";
  ASSERT_TRUE(store().append_audit(e).ok());
  for (const char* change : {"UPDATE audit_log SET action = 'nothing'", "DELETE FROM audit_log",
                             "UPDATE audit_log SET id = 9"}) {
    auto refused = sql().exec(change);
    ASSERT_FALSE(refused.ok()) << change;
    EXPECT_NE(refused.error().message.find("audit_log is append-only"), std::string::npos)
        << refused.error().message;
  }
  EXPECT_EQ(query("SELECT count(*) FROM audit_log WHERE action = 'login'"), 1);
}

// ---- first start --------------------------------------------------------------------------

TEST_F(AccountsTest, TheFirstStartCreatesAnAdminOnce) {
  const std::string file = dir_.file("initial-admin-password.txt");
  auto first = store().ensure_initial_admin(file);
  ASSERT_TRUE(first.ok()) << first.error().message;
  ASSERT_TRUE(first->has_value());
  const std::string password = **first;
  EXPECT_EQ(password.size(), 24u);
  for (char c : password) {
    EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(c))) << password;
    EXPECT_EQ(std::string("0O1lI").find(c), std::string::npos) << password;
  }
  auto admin = store().get_user("admin");
  ASSERT_TRUE(admin.ok());
  EXPECT_EQ(admin->role, "admin");
  EXPECT_TRUE(store().verify_password("admin", password).ok());

  struct stat st {};
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const auto bytes = testing::file_bytes(file);
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()),
            "username: admin\npassword: " + password + "\n");

  auto second = store().ensure_initial_admin(file);
  ASSERT_TRUE(second.ok()) << second.error().message;
  EXPECT_FALSE(second->has_value());
  EXPECT_EQ(*store().count_users(), 1);

  // Another run's password is different.
  TempDir other;
  auto elsewhere = AccountStore::open(other.file("bead.db"));
  ASSERT_TRUE(elsewhere.ok());
  auto another = elsewhere->ensure_initial_admin(other.file("pw.txt"));
  ASSERT_TRUE(another.ok() && another->has_value());
  EXPECT_NE(**another, password);
}

TEST_F(AccountsTest, TheFirstStartRefusesAnExistingPasswordFile) {
  const std::string file = dir_.file("initial-admin-password.txt");
  testing::write_file(file, "old content");
  auto refused = store().ensure_initial_admin(file);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "output_exists");
  EXPECT_EQ(refused.error().field, "password_file");
  EXPECT_NE(refused.error().message.find(file), std::string::npos) << refused.error().message;
  const auto bytes = testing::file_bytes(file);
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()), "old content");
  EXPECT_EQ(*store().count_users(), 0);  // nothing committed

  // A missing directory: no user either.
  auto no_dir = store().ensure_initial_admin(dir_.file("missing/pw.txt"));
  ASSERT_FALSE(no_dir.ok());
  EXPECT_EQ(no_dir.error().code, "cannot_write");
  EXPECT_EQ(*store().count_users(), 0);
}

TEST_F(AccountsTest, NoInitialAdminWhenUsersExist) {
  user("alice", "admin");
  const std::string file = dir_.file("initial-admin-password.txt");
  auto none = store().ensure_initial_admin(file);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  EXPECT_FALSE(std::filesystem::exists(file));
}

// ---- patients' owner ----------------------------------------------------------------------

TEST_F(AccountsTest, PatientsHaveAnOptionalOwner) {
  const UserRecord alice = user("alice");
  auto patients = Store::open(dir_.file("bead.db"));
  ASSERT_TRUE(patients.ok());
  auto p = patients->create_patient(
      NewPatient{"P-1", 1950, "left", "", std::nullopt, "", std::nullopt, "unknown"});
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(query("SELECT count(*) FROM patients WHERE owner_id IS NULL"), 1);
  ASSERT_TRUE(sql().exec("UPDATE patients SET owner_id = " + std::to_string(alice.id)).ok());
  auto dangling = sql().exec("UPDATE patients SET owner_id = 999");
  ASSERT_FALSE(dangling.ok());
  EXPECT_EQ(dangling.error().code, "db_foreign_key");
}

}  // namespace
}  // namespace bead::db
