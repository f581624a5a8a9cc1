// The test support's child processes: a test that dies without its teardown (a timeout's SIGKILL,
// a sanitizer's abort) takes its children with it, so none is left to load the tests after it.
#include "test_support/child_process.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

using namespace std::chrono_literals;

// Gone, or a zombie its new parent has yet to reap.
bool gone(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;
  const std::size_t paren = line.rfind(')');
  return paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'Z';
}

TEST(ChildProcess, AChildDiesWithTheTestThatStartedIt) {
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t test = ::fork();
  ASSERT_GE(test, 0);
  if (test == 0) {
    // The "test": starts a child, tells its PID, then waits to be killed.
    ::close(pipe_fds[0]);
    test_support::ChildProcess sleeper({"/bin/sleep", "60"});
    const pid_t pid = sleeper.pid();
    (void)!::write(pipe_fds[1], &pid, sizeof pid);
    ::pause();
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  pid_t sleeper = -1;
  ASSERT_EQ(::read(pipe_fds[0], &sleeper, sizeof sleeper), static_cast<ssize_t>(sizeof sleeper));
  ::close(pipe_fds[0]);
  ASSERT_FALSE(gone(sleeper));

  ::kill(test, SIGKILL);  // no destructor runs: what a timeout does to a test
  int status = 0;
  ASSERT_EQ(::waitpid(test, &status, 0), test);
  EXPECT_TRUE(test_support::wait_until([&] { return gone(sleeper); }, 5s, 20ms))
      << "the child outlived the test that started it";
  if (!gone(sleeper)) ::kill(sleeper, SIGKILL);
  // The killed test could not remove its child's log: it goes here.
  const std::string prefix = "seat-test-" + std::to_string(test) + "-";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/tmp", ec)) {
    if (entry.path().filename().string().rfind(prefix, 0) == 0) {
      std::filesystem::remove(entry.path(), ec);
    }
  }
}

TEST(ChildProcess, AProgramThatCannotRunIsAnErrorAtOnce) {
  EXPECT_THROW(test_support::ChildProcess({"/nonexistent/program"}), std::runtime_error);
}

}  // namespace
