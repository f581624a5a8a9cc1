#include "cabin_panel/accounts.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <algorithm>
#include <charconv>
#include <sstream>

#include "common/hex.hpp"

namespace cabin_panel {
namespace {

constexpr int kMaxIterations = 100'000'000;

std::optional<std::string> from_hex(std::string_view hex) {
  if (hex.size() % 2 != 0) return std::nullopt;
  std::string out;
  out.reserve(hex.size() / 2);
  for (std::size_t i = 0; i < hex.size(); i += 2) {
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(hex.data() + i, hex.data() + i + 2, value, 16);
    if (ec != std::errc() || end != hex.data() + i + 2) return std::nullopt;
    out += static_cast<char>(value);
  }
  return out;
}

std::string pbkdf2(std::string_view password, std::string_view salt, int iterations) {
  std::string out(kHashBytes, '\0');
  const int ok =
      PKCS5_PBKDF2_HMAC(password.data(), static_cast<int>(password.size()),
                        reinterpret_cast<const unsigned char*>(salt.data()),
                        static_cast<int>(salt.size()), iterations, EVP_sha256(),
                        static_cast<int>(out.size()), reinterpret_cast<unsigned char*>(out.data()));
  if (ok != 1) throw AccountsError("PBKDF2 failed (OpenSSL)");
  return out;
}

std::vector<std::string_view> fields_of(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

}  // namespace

std::string_view to_string(Role role) {
  switch (role) {
    case Role::kViewer:
      return "viewer";
    case Role::kCrew:
      return "crew";
    case Role::kMaintenance:
      return "maintenance";
  }
  return "viewer";
}

std::optional<Role> parse_role(std::string_view text) {
  for (const Role r : {Role::kViewer, Role::kCrew, Role::kMaintenance}) {
    if (text == to_string(r)) return r;
  }
  return std::nullopt;
}

bool is_valid_user_name(std::string_view user) {
  if (user.empty() || user.size() > 32) return false;
  return std::all_of(user.begin(), user.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
  });
}

Account make_account(std::string user, Role role, std::string_view password, std::string salt,
                     int iterations) {
  if (!is_valid_user_name(user)) {
    throw AccountsError("user name '" + user + "' must be 1..32 of [a-z0-9._-]");
  }
  if (password.size() < kMinPasswordChars) {
    throw AccountsError("the password must have at least " + std::to_string(kMinPasswordChars) +
                        " characters");
  }
  if (salt.size() < kSaltBytes) {
    throw AccountsError("the salt must have at least " + std::to_string(kSaltBytes) + " bytes");
  }
  if (iterations < kMinIterations || iterations > kMaxIterations) {
    throw AccountsError("iterations must be " + std::to_string(kMinIterations) + ".." +
                        std::to_string(kMaxIterations));
  }
  Account a{std::move(user), role, iterations, std::move(salt), {}};
  a.hash = pbkdf2(password, a.salt, iterations);
  return a;
}

bool verify_password(const Account& account, std::string_view password) {
  if (account.hash.size() != kHashBytes || account.iterations < kMinIterations) return false;
  const std::string computed = pbkdf2(password, account.salt, account.iterations);
  return CRYPTO_memcmp(computed.data(), account.hash.data(), kHashBytes) == 0;
}

Accounts Accounts::parse(std::string_view text, const std::string& origin) {
  Accounts out;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    const std::vector<std::string_view> f = fields_of(line);
    if (f.empty()) continue;
    const std::string where = origin + ":" + std::to_string(line_no) + ": ";
    if (f.size() != 6) {
      throw AccountsError(where + "expected 'user role " + std::string(kPasswordScheme) +
                          " iterations salt hash', found " + std::to_string(f.size()) + " fields");
    }
    Account a;
    a.user = std::string(f[0]);
    if (!is_valid_user_name(a.user)) {
      throw AccountsError(where + "user name '" + a.user + "' must be 1..32 of [a-z0-9._-]");
    }
    const std::optional<Role> role = parse_role(f[1]);
    if (!role) {
      throw AccountsError(where + "unknown role '" + std::string(f[1]) +
                          "' (viewer, crew, maintenance)");
    }
    a.role = *role;
    if (f[2] != kPasswordScheme) {
      throw AccountsError(where + "unknown scheme '" + std::string(f[2]) + "' (" +
                          std::string(kPasswordScheme) + ")");
    }
    const auto [it_end, ec] = std::from_chars(f[3].data(), f[3].data() + f[3].size(), a.iterations);
    if (ec != std::errc() || it_end != f[3].data() + f[3].size() || a.iterations < kMinIterations ||
        a.iterations > kMaxIterations) {
      throw AccountsError(where + "iterations '" + std::string(f[3]) + "' must be " +
                          std::to_string(kMinIterations) + ".." + std::to_string(kMaxIterations));
    }
    std::optional<std::string> salt = from_hex(f[4]);
    if (!salt || salt->size() < kSaltBytes) {
      throw AccountsError(where + "the salt must be at least " + std::to_string(kSaltBytes) +
                          " bytes in hex");
    }
    std::optional<std::string> hash = from_hex(f[5]);
    if (!hash || hash->size() != kHashBytes) {
      throw AccountsError(where + "the hash must be " + std::to_string(kHashBytes) +
                          " bytes in hex");
    }
    a.salt = std::move(*salt);
    a.hash = std::move(*hash);
    if (out.find(a.user) != nullptr) {
      throw AccountsError(where + "user '" + a.user + "' is listed twice");
    }
    out.accounts_.push_back(std::move(a));
  }
  return out;
}

std::string Accounts::serialize() const {
  std::ostringstream out;
  out << "# cabin-panel accounts: user role " << kPasswordScheme
      << " iterations salt(hex) hash(hex)\n";
  for (const Account& a : accounts_) {
    out << a.user << ' ' << to_string(a.role) << ' ' << kPasswordScheme << ' ' << a.iterations
        << ' ' << common::to_hex(a.salt) << ' ' << common::to_hex(a.hash) << '\n';
  }
  return out.str();
}

const Account* Accounts::find(std::string_view user) const {
  for (const Account& a : accounts_) {
    if (a.user == user) return &a;
  }
  return nullptr;
}

void Accounts::put(Account account) {
  for (Account& a : accounts_) {
    if (a.user == account.user) {
      a = std::move(account);
      return;
    }
  }
  accounts_.push_back(std::move(account));
}

}  // namespace cabin_panel
