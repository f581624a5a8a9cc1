// The panel's user accounts: one file, one account a line, each password kept as a salted
// PBKDF2-HMAC-SHA256 hash with its own iteration count, so the count can rise for new accounts
// without breaking old ones. docs/cabin-panel.md "Accounts".
//
//   # user role scheme iterations salt(hex) hash(hex)
//   fa2 crew pbkdf2-sha256 600000 6f1c...e2 9a41...07
//
//   cabin_panel::Accounts accounts = cabin_panel::Accounts::parse(text, "/etc/cabin-panel/users");
//   const cabin_panel::Account* a = accounts.find("fa2");
//   if (a && cabin_panel::verify_password(*a, password)) ...
//
// Errors: parse and make_account throw AccountsError naming the line ("users:3: unknown role
// 'pilot'"); verify_password returns false for anything that does not match.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace cabin_panel {

// Ordered: each role may do what the roles before it may.
enum class Role : std::uint8_t {
  kViewer,       // sees everything, changes nothing
  kCrew,         // the flight phase, the crew lockout, alarm acknowledgements
  kMaintenance,  // also procedures and fault resets on a seat
};
std::string_view to_string(Role role);  // "viewer", "crew", "maintenance"
std::optional<Role> parse_role(std::string_view text);

class AccountsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::string_view kPasswordScheme = "pbkdf2-sha256";
// OWASP's 2023 figure for PBKDF2-HMAC-SHA256; one verification is ~0.3 s on the cabin server.
inline constexpr int kDefaultIterations = 600'000;
inline constexpr int kMinIterations = 1'000;  // below this a file is refused (tests use 1,000)
inline constexpr std::size_t kSaltBytes = 16;
inline constexpr std::size_t kHashBytes = 32;
inline constexpr std::size_t kMinPasswordChars = 8;

struct Account {
  std::string user;
  Role role = Role::kViewer;
  int iterations = kDefaultIterations;
  std::string salt;  // raw bytes
  std::string hash;  // raw bytes, kHashBytes
};

// 1..32 of [a-z0-9._-]: the name goes into the hub's audit as "panel:<user>".
bool is_valid_user_name(std::string_view user);

// A new account for `password` with the given salt (kSaltBytes random bytes from the caller).
// Throws AccountsError for a bad name, a password shorter than kMinPasswordChars, or a salt or
// iteration count out of range.
Account make_account(std::string user, Role role, std::string_view password, std::string salt,
                     int iterations = kDefaultIterations);

// Recomputes the hash and compares in constant time.
bool verify_password(const Account& account, std::string_view password);

class Accounts {
 public:
  static Accounts parse(std::string_view text, const std::string& origin);
  std::string serialize() const;  // what parse reads back, with a header comment

  const Account* find(std::string_view user) const;
  void put(Account account);  // adds, or replaces the account of the same user
  const std::vector<Account>& all() const { return accounts_; }

 private:
  std::vector<Account> accounts_;
};

}  // namespace cabin_panel
