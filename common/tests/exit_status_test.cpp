#include "common/exit_status.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

namespace {

// The wait status of a real child that ran `body`.
template <typename Body>
int status_of_child(Body body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    body();
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(DescribeWaitStatus, GivesTheExitCode) {
  EXPECT_EQ(common::describe_wait_status(status_of_child([] { ::_exit(3); })),
            "exited with code 3");
  EXPECT_EQ(common::describe_wait_status(status_of_child([] {})), "exited with code 0");
}

TEST(DescribeWaitStatus, NamesTheSignal) {
  EXPECT_EQ(common::describe_wait_status(status_of_child([] { ::raise(SIGKILL); })),
            "killed by signal 9 (SIGKILL)");
  EXPECT_EQ(common::describe_wait_status(status_of_child([] { ::raise(SIGTERM); })),
            "killed by signal 15 (SIGTERM)");
}

TEST(SignalName, NamesTheCommonSignalsAndFallsBackToTheNumber) {
  EXPECT_EQ(common::signal_name(SIGSEGV), "SIGSEGV");
  EXPECT_EQ(common::signal_name(SIGXCPU), "SIGXCPU");
  EXPECT_EQ(common::signal_name(0), "signal 0");
}

}  // namespace
