// The control socket's line handling (LocalCabinLink::handle_line) without the socket: every
// line gets one JSON answer, whatever its bytes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "cabin_link/agent_local_link.hpp"

namespace {

TEST(LocalLinkLine, WhatIsNotARequestIsAnsweredWithAnError) {
  boost::asio::io_context io;
  seat_agent::LocalCabinLink link(io, "/tmp/unused.sock", "", nullptr,
                                  common::PermissionPolicy(::getuid()));
  // The service's own user: allowed everything, so what answers is the parsing.
  const common::PeerCredentials me{::getpid(), ::getuid(), ::getgid(), {::getgid()}};
  for (const char* line : {"", "{", "1e999", R"({"cmd":"status","id":1e999})", R"([1e999])",
                           R"({"cmd":"fly"})", "42"}) {
    const nlohmann::json reply = nlohmann::json::parse(link.handle_line(line, me), nullptr, false);
    ASSERT_TRUE(reply.is_object()) << line;
    EXPECT_EQ(reply.value("ok", true), false) << line;
    EXPECT_FALSE(reply.value("error", "").empty()) << line;
  }
}

}  // namespace
