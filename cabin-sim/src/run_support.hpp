// Small helpers shared by the parts of a cabin run: its clocks, and the rounding and summaries
// the report is written with. Private to cabin_sim_run.
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace cabin_sim::detail {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// Wall-clock milliseconds since the epoch: the hub and the boards stamp events in these.
double wall_ms();
Clock::duration ms_duration(double ms);
double ms_since(Clock::time_point t);
// Seconds as a steady-clock duration, for deadlines given in (scaled) flight seconds.
Clock::duration s_duration(double s);

double round1(double v);
double round2(double v);

// {count, p50, p99, max, min, mean} rounded to 0.01, or null for no values.
ojson summary_json(const std::vector<double>& values);
double median(std::vector<double> v);
// "a, b, c".
std::string join(const std::vector<std::string>& items);

}  // namespace cabin_sim::detail
