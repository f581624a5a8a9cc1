// cabin-pki: makes and keeps a cabin's DDS Security files (docs/cabin-pki.md).
//
//   cabin-pki init --out /srv/cabin-pki --seats 1A-30K --crew 4 --tech 2 --cabin D-ABCD
//   cabin-pki init --out /srv/cabin-pki --seat-map cabin-seats.txt
//   cabin-pki add-node --pki /srv/cabin-pki --seat 31A        # or --node crew-purser
//   cabin-pki retire --pki /srv/cabin-pki --node seat-31A     # new permissions CA
//   cabin-pki renew --pki /srv/cabin-pki --permissions-days 30
//   cabin-pki check /srv/cabin-pki/seat-12C                   # or the copy on the seat
//
// Each node's directory is copied as it is to that node; nodes.json says what expires when.
//
// Exit codes: 0 ok; 1 failed (I/O, OpenSSL); 2 bad arguments, or a request that cannot be met
// (bad seat range or seat map, non-empty --out, unknown or existing node); 3 check: the node's
// files are unusable (the first problem is printed).
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "common/version.hpp"
#include "pki/error.hpp"
#include "pki/names.hpp"
#include "pki/node_check.hpp"
#include "pki/pki_dir.hpp"
#include "pki/validity.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;
constexpr int kExitUnusable = 3;

constexpr const char* kExitCodes =
    "Exit codes: 0 ok; 1 failed (I/O, OpenSSL); 2 bad arguments or a request that cannot be met "
    "(bad seat range or seat map, non-empty --out, unknown or existing node); 3 check: the "
    "node's files are unusable.";

struct Arguments {
  std::string out;
  std::string pki;
  std::string seats;
  std::string seat_map;
  std::string cabin = "cabin";
  int crew = 1;
  int tech = 1;
  int cert_days = 730;
  int permissions_days = 30;
  int ca_days = 3650;
  std::string node;
  std::string seat;
  std::string valid_until;
  std::string node_dir;
};

struct Subcommands {
  CLI::App* init = nullptr;
  CLI::App* add = nullptr;
  CLI::App* retire = nullptr;
  CLI::App* renew = nullptr;
  CLI::App* check = nullptr;
};

void add_commands(CLI::App& app, Arguments& a, Subcommands& s) {
  const auto days = CLI::Range(1, 36'500);
  s.init = app.add_subcommand("init", "make the CAs, the governance and every node's files");
  s.init->add_option("--out", a.out, "the new PKI directory (absent or empty)")->required();
  auto* seats = s.init->add_option("--seats", a.seats, "seat range, e.g. 1A-5F (rows x letters)");
  s.init->add_option("--seat-map", a.seat_map, "file of seat ids, one per line (# comments)")
      ->check(CLI::ExistingFile)
      ->excludes(seats);
  s.init->add_option("--crew", a.crew, "crew nodes crew-1..crew-N")->check(CLI::Range(0, 999));
  s.init->add_option("--tech", a.tech, "technician nodes tech-1..tech-N")
      ->check(CLI::Range(0, 999));
  s.init->add_option("--cabin", a.cabin, "cabin name, O= of every certificate subject");
  s.init->add_option("--cert-days", a.cert_days, "certificate validity (days)")->check(days);
  s.init->add_option("--permissions-days", a.permissions_days, "permissions validity (days)")
      ->check(days);
  s.init->add_option("--ca-days", a.ca_days, "validity of both CAs (days)")->check(days);

  s.add = app.add_subcommand("add-node", "a new node from the existing CAs");
  s.add->add_option("--pki", a.pki, "the PKI directory")->required()->check(CLI::ExistingDirectory);
  auto* node = s.add->add_option("--node", a.node, "cabin-hub, seat-<id>, crew-<n>, tech-<n>");
  s.add->add_option("--seat", a.seat, "seat id, for --node seat-<id>")->excludes(node);
  s.add->add_option("--valid-until", a.valid_until,
                    "certificate and permissions end that day (YYYY-MM-DD, UTC; may be past)");
  s.add->add_option("--cert-days", a.cert_days, "certificate validity (days)")->check(days);
  s.add->add_option("--permissions-days", a.permissions_days, "permissions validity (days)")
      ->check(days);

  s.retire = app.add_subcommand("retire", "remove a node and replace the permissions CA");
  s.retire->add_option("--pki", a.pki, "the PKI directory")
      ->required()
      ->check(CLI::ExistingDirectory);
  auto* retired = s.retire->add_option("--node", a.node, "the node to retire");
  s.retire->add_option("--seat", a.seat, "seat id, for --node seat-<id>")->excludes(retired);

  s.renew = app.add_subcommand("renew", "sign every node's permissions again, from now");
  s.renew->add_option("--pki", a.pki, "the PKI directory")
      ->required()
      ->check(CLI::ExistingDirectory);
  s.renew->add_option("--permissions-days", a.permissions_days, "permissions validity (days)")
      ->check(days);

  s.check = app.add_subcommand("check", "whether a node's directory is usable now");
  s.check->add_option("NODE_DIR", a.node_dir, "a node's directory")->required();
}

// --node or --seat, checked; throws PkiError (kBadInput).
std::string chosen_node(const Arguments& a) {
  std::string node = a.seat.empty() ? a.node : pki::seat_node(a.seat);
  if (node.empty()) throw pki::PkiError("--node or --seat is required", pki::ErrorKind::kBadInput);
  if (!pki::node_kind(node)) {
    throw pki::PkiError(
        "'" + node + "' is not a node name (cabin-hub, seat-<id>, crew-<name>, " + "tech-<name>)",
        pki::ErrorKind::kBadInput);
  }
  return node;
}

void print_redeploy(const std::filesystem::path& pki, const std::vector<std::string>& nodes) {
  std::cout << "redeploy these node directories from " << pki.string() << " (" << nodes.size()
            << "):";
  for (const std::string& n : nodes) std::cout << " " << n;
  std::cout << "\n";
}

int init_command(const Arguments& a, pki::TimePoint now) {
  if (a.seats.empty() == a.seat_map.empty()) {
    throw pki::PkiError("init needs --seats RANGE or --seat-map FILE", pki::ErrorKind::kBadInput);
  }
  pki::InitOptions o;
  o.cabin = a.cabin;
  o.seats = a.seats.empty() ? pki::read_seat_map(a.seat_map) : pki::parse_seat_range(a.seats);
  o.crew = a.crew;
  o.tech = a.tech;
  o.cert_days = a.cert_days;
  o.permissions_days = a.permissions_days;
  o.ca_days = a.ca_days;
  const pki::PkiIndex index = pki::init_pki(a.out, o, now);
  const pki::NodeRecord& any = index.nodes.front();
  std::cout << "made " << index.nodes.size() << " nodes in " << a.out << " for cabin "
            << index.cabin << " (" << o.seats.size() << " seats, " << o.crew << " crew, " << o.tech
            << " tech): certificates until " << pki::format_date(any.certificate.not_after)
            << ", permissions until " << pki::format_date(any.permissions.not_after) << "\n";
  return kExitOk;
}

int add_command(const Arguments& a, pki::TimePoint now) {
  pki::AddNodeOptions o;
  o.node = chosen_node(a);
  o.cert_days = a.cert_days;
  o.permissions_days = a.permissions_days;
  if (!a.valid_until.empty()) o.valid_until = pki::parse_valid_until(a.valid_until);
  const pki::NodeRecord r = pki::add_node(a.pki, o, now);
  if (r.certificate.not_after < now) {
    std::cerr << "cabin-pki: warning: " << r.node << " expired on "
              << pki::format_date(r.certificate.not_after)
              << ": its certificate and permissions are refused (for tests of refusal)\n";
  }
  std::cout << "added " << r.node << " in " << (std::filesystem::path(a.pki) / r.node).string()
            << ": certificate until " << pki::format_date(r.certificate.not_after)
            << ", permissions until " << pki::format_date(r.permissions.not_after) << "\n";
  return kExitOk;
}

int retire_command(const Arguments& a, pki::TimePoint now) {
  const std::string node = chosen_node(a);
  const std::vector<std::string> remaining = pki::retire_node(a.pki, node, now);
  const pki::PkiIndex index = pki::read_index(a.pki);
  std::cout << "retired " << node << "; new permissions CA " << index.permissions_ca.subject
            << ": its old permissions are refused by every node that has the new files\n";
  print_redeploy(a.pki, remaining);
  std::cout << "(all together: nodes with the old and the new permissions CA refuse each other)\n";
  return kExitOk;
}

int renew_command(const Arguments& a, pki::TimePoint now) {
  const std::vector<std::string> nodes = pki::renew_permissions(a.pki, a.permissions_days, now);
  std::cout << "renewed the permissions of " << nodes.size() << " nodes until "
            << pki::format_date(pki::Validity::days_from(now, a.permissions_days).not_after)
            << "\n";
  print_redeploy(a.pki, nodes);
  return kExitOk;
}

int check_command(const Arguments& a, pki::TimePoint now) {
  const std::string problem = pki::check_node(a.node_dir, now);
  if (!problem.empty()) {
    std::cout << problem << "\n";
    return kExitUnusable;
  }
  const std::optional<pki::NodeValidity> v = pki::node_validity(a.node_dir);
  if (!v) {  // check_node read the same files a moment ago: only a change since gets here
    std::cout << a.node_dir << ": changed while being checked\n";
    return kExitUnusable;
  }
  std::cout << "ok: " << v->node << " (certificate until "
            << pki::format_date(v->certificate_not_after) << ", permissions until "
            << pki::format_date(v->permissions_not_after) << ")\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "cabin-pki: a cabin's DDS Security files (CAs, governance, node identities and "
      "permissions)"};
  common::add_version_flag(app, "cabin-pki");
  app.footer(kExitCodes);
  app.require_subcommand(1);
  Arguments a;
  Subcommands s;
  add_commands(app, a, s);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }
  const pki::TimePoint now = pki::Clock::now();
  try {
    if (s.init->parsed()) return init_command(a, now);
    if (s.add->parsed()) return add_command(a, now);
    if (s.retire->parsed()) return retire_command(a, now);
    if (s.renew->parsed()) return renew_command(a, now);
    return check_command(a, now);
  } catch (const pki::PkiError& e) {
    std::cerr << "cabin-pki: " << e.what() << "\n";
    return e.kind() == pki::ErrorKind::kBadInput ? kExitUsage : kExitFailed;
  } catch (const std::exception& e) {
    std::cerr << "cabin-pki: " << e.what() << "\n";
    return kExitFailed;
  }
}
