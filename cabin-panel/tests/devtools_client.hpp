// Debian's chromium, headless, driven over the DevTools protocol for the panel's browser test:
// started with its own profile directory and --remote-debugging-port=0, it names its port in
// <profile>/DevToolsActivePort; one WebSocket (Boost.Beast) to the browser target carries the
// commands of one page (Target.attachToTarget, flatten). Stopped by its PID.
//
//   panel_test::Chromium chromium(profile_dir);
//   panel_test::DevTools page(chromium.port(), chromium.browser_path());
//   page.open("https://127.0.0.1:8443/");
//   nlohmann::json v = page.evaluate("document.title");
#pragma once

#include <sys/socket.h>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "test_support/child_process.hpp"

namespace panel_test {

namespace beast = boost::beast;
namespace asio = boost::asio;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

inline constexpr const char* kChromium = "/usr/bin/chromium";

class Chromium {
 public:
  explicit Chromium(std::string profile_dir) : profile_(std::move(profile_dir)) {
    // root needs --no-sandbox; the throwaway certificate is the test's own, so certificate
    // errors are the expected ones (the panel's TLS itself is checked by panel_process_test).
    child_ = std::make_unique<test_support::ChildProcess>(std::vector<std::string>{
        kChromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
        "--disable-extensions", "--disable-background-networking", "--disable-sync",
        "--ignore-certificate-errors", "--remote-debugging-address=127.0.0.1",
        "--remote-debugging-port=0", "--user-data-dir=" + profile_, "about:blank"});
    const std::string file = profile_ + "/DevToolsActivePort";
    if (!test_support::wait_until(
            [&] {
              std::ifstream in(file);
              std::getline(in, port_text_);
              std::getline(in, browser_path_);
              return !port_text_.empty() && !browser_path_.empty();
            },
            std::chrono::seconds(60), std::chrono::milliseconds(100))) {
      throw std::runtime_error("chromium did not start: " + child_->output());
    }
  }
  std::uint16_t port() const { return static_cast<std::uint16_t>(std::stoi(port_text_)); }
  const std::string& browser_path() const { return browser_path_; }
  std::string output() const { return child_->output(); }

 private:
  std::string profile_;
  std::string port_text_;
  std::string browser_path_;
  std::unique_ptr<test_support::ChildProcess> child_;
};

class DevTools {
 public:
  DevTools(std::uint16_t port, const std::string& browser_path) : ws_(ioc_) {
    beast::get_lowest_layer(ws_).connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    timeval tv{10, 0};  // every read bounded
    const int fd = beast::get_lowest_layer(ws_).native_handle();
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ws_.read_message_max(64 * 1024 * 1024);
    ws_.handshake("127.0.0.1:" + std::to_string(port), browser_path);
  }

  // A new page at url, attached: later commands go to it.
  void open(const std::string& url) {
    const nlohmann::json target = command("Target.createTarget", {{"url", url}});
    const nlohmann::json attached =
        command("Target.attachToTarget", {{"targetId", target.at("targetId")}, {"flatten", true}});
    session_ = attached.at("sessionId").get<std::string>();
  }

  // The value of a JavaScript expression in the page (awaited if a promise).
  nlohmann::json evaluate(const std::string& expression) {
    const nlohmann::json r =
        command("Runtime.evaluate",
                {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}});
    if (r.contains("exceptionDetails")) {
      throw std::runtime_error("page exception: " + r["exceptionDetails"].dump());
    }
    return r.at("result").value("value", nlohmann::json());
  }

  nlohmann::json command(const std::string& method, nlohmann::json params) {
    const int id = ++next_id_;
    nlohmann::json msg = {{"id", id}, {"method", method}, {"params", std::move(params)}};
    if (!session_.empty() && method.rfind("Target.", 0) != 0) msg["sessionId"] = session_;
    ws_.write(asio::buffer(msg.dump()));
    for (int i = 0; i < 10'000; ++i) {  // events come between; each read bounded by the timeout
      beast::flat_buffer buffer;
      ws_.read(buffer);
      const nlohmann::json reply = nlohmann::json::parse(beast::buffers_to_string(buffer.data()));
      if (reply.value("id", -1) != id) continue;
      if (reply.contains("error")) throw std::runtime_error(method + ": " + reply["error"].dump());
      return reply.value("result", nlohmann::json::object());
    }
    throw std::runtime_error(method + ": no reply");
  }

 private:
  asio::io_context ioc_;
  websocket::stream<tcp::socket> ws_;
  std::string session_;
  int next_id_ = 0;
};

}  // namespace panel_test
