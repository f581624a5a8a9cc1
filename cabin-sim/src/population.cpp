#include "cabin_sim/population.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>

#include "common/numbers.hpp"

namespace cabin_sim {

std::vector<SeatPlan> plan_cabin(int seats, std::uint64_t seed) {
  if (seats < 1 || seats > 200) {
    throw std::invalid_argument("--seats " + std::to_string(seats) + " is outside 1..200");
  }
  std::mt19937_64 rng(seed);
  // The thesis's range and the middle: 5th to 95th percentile, both sexes.
  static constexpr int kPercentiles[] = {5, 25, 50, 75, 95};
  std::uniform_int_distribution<int> percentile(0, 4);
  std::uniform_int_distribution<int> recline_step(0, 3);  // 100, 105, 110, 115 deg
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<SeatPlan> plan;
  for (int i = 0; i < seats; ++i) {
    SeatPlan s;
    s.index = i;
    s.seat_id = std::to_string(i / 6 + 1) + std::string(1, static_cast<char>('A' + i % 6));
    // Alternate sexes so even a small cabin has both; the percentile is drawn.
    char name[8];
    std::snprintf(name, sizeof name, "%c%02d", i % 2 == 0 ? 'f' : 'm',
                  kPercentiles[percentile(rng)]);
    s.passenger = name;
    char id[32];
    std::snprintf(id, sizeof id, "pax-%04d-%04x", i + 1, static_cast<unsigned>(rng() & 0xFFFFu));
    s.passenger_id = id;
    s.recline_deg = 100.0 + 5.0 * recline_step(rng);
    s.posture = unit(rng) < 0.2 ? "slouched" : "upright";
    s.seed = seed * 1000 + static_cast<std::uint64_t>(i) + 1;
    s.unit_serial = "SIM-" + s.seat_id;
    plan.push_back(s);
  }
  return plan;
}

namespace {

bool is_body(const std::string& body) {
  if (body.size() < 2 || body.size() > 3 || (body[0] != 'f' && body[0] != 'm')) return false;
  const std::optional<int> percentile = common::parse_number<int>(body.substr(1));
  return body.find_first_not_of("0123456789", 1) == std::string::npos && percentile &&
         *percentile >= 1 && *percentile <= 99;
}

bool is_passenger_id(const std::string& id) {
  if (id.empty() || id.size() > 32) return false;
  for (char c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') {
      return false;
    }
  }
  return true;
}

}  // namespace

void seat_passengers(std::vector<SeatPlan>& plan, const std::string& text,
                     const std::string& origin) {
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  std::size_t seated = 0;
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument(origin + ":" + std::to_string(number) + ": " + what);
  };
  while (std::getline(lines, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string id;
    if (!(words >> id)) continue;
    std::string body;
    std::string posture;
    std::string recline_text;
    std::string extra;
    if (!(words >> body >> posture >> recline_text) || (words >> extra)) {
      fail("expected 'PASSENGER_ID BODY POSTURE RECLINE_DEG', e.g. 'pax-0001 m50 upright 105'");
    }
    if (!is_passenger_id(id))
      fail("'" + id + "' is not a passenger id (1..32 of A-Z a-z 0-9 - _ .)");
    if (!is_body(body)) fail("'" + body + "' is not a body (f or m and a percentile 1..99)");
    if (posture != "upright" && posture != "slouched") {
      fail("'" + posture + "' is not a posture (upright, slouched)");
    }
    const std::optional<double> recline = common::parse_number<double>(recline_text);
    if (!recline || *recline < 90.0 || *recline > 125.0) {
      fail("'" + recline_text + "' is not a recline in 90..125 deg");
    }
    if (seated == plan.size())
      fail("more passengers than the cabin's " + std::to_string(plan.size()) + " seats");
    for (std::size_t i = 0; i < seated; ++i) {
      if (plan[i].passenger_id == id)
        fail("'" + id + "' is seated twice (at " + plan[i].seat_id + ")");
    }
    SeatPlan& s = plan[seated++];
    s.passenger_id = id;
    s.passenger = body;
    s.posture = posture;
    s.recline_deg = *recline;
  }
  if (seated != plan.size()) {
    throw std::invalid_argument(origin + ": " + std::to_string(seated) + " passengers for " +
                                std::to_string(plan.size()) + " seats");
  }
}

void install_units(std::vector<SeatPlan>& plan,
                   const std::vector<std::pair<std::string, std::string>>& serial_by_seat) {
  for (const auto& unit : serial_by_seat) {
    const std::string& seat_id = unit.first;
    const std::string& serial = unit.second;
    auto seat = std::find_if(plan.begin(), plan.end(),
                             [&](const SeatPlan& s) { return s.seat_id == seat_id; });
    if (seat == plan.end()) {
      throw std::invalid_argument("--unit " + seat_id + "=" + serial + ": no seat " + seat_id +
                                  " in this cabin");
    }
    if (serial.empty()) throw std::invalid_argument("--unit " + seat_id + "=: no serial");
    seat->unit_serial = serial;
  }
  for (std::size_t i = 0; i < plan.size(); ++i) {
    for (std::size_t j = i + 1; j < plan.size(); ++j) {
      if (plan[i].unit_serial == plan[j].unit_serial) {
        throw std::invalid_argument("unit " + plan[i].unit_serial + " is at both " +
                                    plan[i].seat_id + " and " + plan[j].seat_id);
      }
    }
  }
}

std::vector<int> select_seats(const std::vector<SeatPlan>& plan, const std::string& which) {
  std::vector<int> out;
  if (which.empty() || which == "all") {
    for (const SeatPlan& s : plan) out.push_back(s.index);
    return out;
  }
  for (const SeatPlan& s : plan) {
    if (s.seat_id == which) return {s.index};
  }
  // A seat number, 1-based: digits only (no sign).
  if (which.find_first_not_of("0123456789") == std::string::npos) {
    const std::optional<int> n = common::parse_number<int>(which);
    if (n && *n >= 1 && *n <= static_cast<int>(plan.size())) return {*n - 1};
  }
  throw std::invalid_argument("seat '" + which + "' is not in this cabin (1.." +
                              std::to_string(plan.size()) + ", a seat id like " +
                              plan.front().seat_id + ", or all)");
}

}  // namespace cabin_sim
