// A process's CPU time and resident memory, read from /proc, for the benchmarks that measure a
// running service from outside (what a maintenance planner would see in `top`).
#pragma once

#include <sys/types.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace test_support {

struct ProcSample {
  double cpu_s = 0;    // user + system time so far
  double rss_mib = 0;  // VmRSS now
};

inline ProcSample sample(pid_t pid) {
  ProcSample s;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');
  if (close != std::string::npos) {
    std::istringstream rest(text.substr(close + 2));
    std::vector<std::string> f;
    for (std::string w; rest >> w && f.size() < 13;) f.push_back(w);
    if (f.size() >= 13) {  // fields 14 and 15 of stat(5): utime, stime
      s.cpu_s = (std::stod(f[11]) + std::stod(f[12])) / static_cast<double>(::sysconf(_SC_CLK_TCK));
    }
  }
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) s.rss_mib = std::stod(line.substr(6)) / 1024.0;
  }
  return s;
}

}  // namespace test_support
