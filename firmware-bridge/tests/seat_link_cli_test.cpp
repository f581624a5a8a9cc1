// seat-link as a technician runs it: real processes, a simulated board on a pty, the exit codes
// and messages for a missing device, a non-terminal and the wrong protocol.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "test_support/child_process.hpp"

using namespace std::chrono_literals;
using test_support::ChildProcess;

namespace {

struct ToolRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs seat-link to completion (bounded: killed after the limit).
ToolRun run_seat_link(std::vector<std::string> args, std::chrono::milliseconds limit = 15s) {
  args.insert(args.begin(), SEAT_LINK);
  ChildProcess process(args);
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (process.running() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  const int status = process.stop();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, process.output()};
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace

TEST(SeatLinkCli, DumpJsonPrintsOneObjectPerFrameThenTheCounters) {
  const std::string link = test_support::unique_tmp_path("seat-link-cli");
  ChildProcess board({SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link", link, "--rate", "50"});
  ASSERT_TRUE(test_support::wait_for_path(link, 5s));
  const ToolRun run =
      run_seat_link({"dump", "--device", link, "--protocol", "v1", "--frames", "5", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::vector<nlohmann::json> objects;
  for (const auto& line : lines_of(run.output)) {
    if (!line.empty() && line.front() == '{') objects.push_back(nlohmann::json::parse(line));
  }
  ASSERT_EQ(objects.size(), 6u) << run.output;
  for (std::size_t i = 0; i < 5; ++i) {
    const auto& frame = objects[i];
    EXPECT_TRUE(frame.contains("seq"));
    EXPECT_TRUE(frame.contains("t"));
    EXPECT_EQ(frame["conductance_us"].size(), 72u);
    EXPECT_EQ(frame["pressure_adc"].size(), 4u);
    if (i > 0) {
      EXPECT_EQ(frame["seq"].get<int>(), objects[i - 1]["seq"].get<int>() + 1);
    }
  }
  const auto& counters = objects.back()["counters"];
  EXPECT_EQ(counters["frames"], 5);
  EXPECT_EQ(counters["dropped_total"], 0);
  EXPECT_TRUE(counters["dropped"].contains("bad_crc"));
}

TEST(SeatLinkCli, DumpOfTheWrongProtocolSaysSoAndExitsThree) {
  const std::string link = test_support::unique_tmp_path("seat-link-cli");
  ChildProcess board({SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link", link, "--rate", "50"});
  ASSERT_TRUE(test_support::wait_for_path(link, 5s));
  const ToolRun run = run_seat_link(
      {"dump", "--device", link, "--protocol", "thesis", "--baud", "115200", "--timeout-s", "1"});
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("no valid thesis frame"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("Is --protocol right"), std::string::npos) << run.output;
}

TEST(SeatLinkCli, AMissingDeviceIsReportedWithExitTwo) {
  const ToolRun run =
      run_seat_link({"dump", "--device", "/tmp/no-such-seat-tty", "--protocol", "v1"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("/tmp/no-such-seat-tty: No such file or directory"), std::string::npos)
      << run.output;
}

TEST(SeatLinkCli, APathThatIsNotATerminalIsReportedWithExitTwo) {
  const std::string file = test_support::unique_tmp_path("seat-link-cli-file");
  std::ofstream(file) << "not a tty";
  const ToolRun run = run_seat_link({"send", "--device", file, "--protocol", "v1", "inflate"});
  std::remove(file.c_str());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("not a serial device"), std::string::npos) << run.output;
}

TEST(SeatLinkCli, AnUnknownProtocolIsRejectedBeforeAnythingIsOpened) {
  const ToolRun run = run_seat_link({"dump", "--device", "/dev/null", "--protocol", "v2"});
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("--protocol"), std::string::npos) << run.output;
}

TEST(SeatLinkCli, SendInflateIsConfirmedByTheV1BoardsStatus) {
  const std::string link = test_support::unique_tmp_path("seat-link-cli");
  ChildProcess board({SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link", link, "--rate", "50"});
  ASSERT_TRUE(test_support::wait_for_path(link, 5s));
  const ToolRun run =
      run_seat_link({"send", "--device", link, "--protocol", "v1", "inflate", "--volts", "8"});
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("valves 0x07, compressor 8 V"), std::string::npos) << run.output;
}

TEST(SeatLinkCli, SendToAThesisBoardGoesOutRightAfterALineEnd) {
  const std::string link = test_support::unique_tmp_path("seat-link-cli");
  ChildProcess board({SEAT_BOARD_SIM, "--protocol", "thesis", "--pty-link", link, "--rate", "20",
                      "--baud", "115200"});
  ASSERT_TRUE(test_support::wait_for_path(link, 5s));
  const ToolRun run = run_seat_link(
      {"send", "--device", link, "--protocol", "thesis", "--baud", "115200", "deflate"});
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("sent 'deflate' (\"01\") after a line end"), std::string::npos)
      << run.output;
  // The sketch reads the two bytes after printing its next line (50 ms at 20 Hz): give it four.
  std::this_thread::sleep_for(200ms);
  board.stop();
  EXPECT_NE(board.output().find("commands applied 1"), std::string::npos) << board.output();
}
