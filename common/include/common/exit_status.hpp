// What a child's wait status says, in words, for the messages a tool prints when a process it
// started has ended: "exited with code 3", "killed by signal 9 (SIGKILL)".
//
//   int status = 0;
//   ::waitpid(pid, &status, 0);
//   log("seat 1B: seat-agent " + common::describe_wait_status(status));
#pragma once

#include <string>

namespace common {

// status as waitpid() returns it; "exited with code 0" for a clean exit.
std::string describe_wait_status(int status);

// "SIGKILL", "SIGSEGV", ...; "signal 42" for one without a name here.
std::string signal_name(int signal);

}  // namespace common
