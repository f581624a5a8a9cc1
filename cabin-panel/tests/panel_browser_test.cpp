// The panel's page in a real browser: Debian's chromium, headless, driven over the DevTools
// protocol against cabin-panel before a real hub with three seats. A crew member logs in
// through the page's form; the seat elements appear with data-seat / data-mode; the lockout
// button is pressed and the seats' data-mode changes to "locked" from the live stream. Also the
// bytes the page took to load (the figure in docs/benchmarks.md).
#include <gtest/gtest.h>

#include "devtools_client.hpp"
#include "panel_cabin.hpp"

namespace panel_test {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

constexpr const char* kSeatsScript =
    "JSON.stringify(Object.fromEntries([...document.querySelectorAll('[data-seat]')]"
    ".map(e => [e.dataset.seat, e.dataset.mode])))";

class PanelBrowser : public PanelCabin {};

TEST_F(PanelBrowser, SeatElementsAppearAndFollowTheLockout) {
  start_cabin(70);
  Chromium chromium(dir_ + "/chromium-profile");
  DevTools page(chromium.port(), chromium.browser_path());
  page.open("https://127.0.0.1:" + std::to_string(port_) + "/");

  const auto wait_page = [&](const std::string& expression, milliseconds limit) {
    return test_support::wait_until(
        [&] {
          try {
            return page.evaluate(expression) == json(true);
          } catch (const std::exception&) {
            return false;  // navigating: no context yet
          }
        },
        limit, milliseconds(200));
  };
  ASSERT_TRUE(
      wait_page("!!document.getElementById('login-view') && "
                "!document.getElementById('login-view').hidden",
                milliseconds(30'000)))
      << chromium.output();
  // Before logging in, the page shows no seat (the API refused it).
  EXPECT_EQ(page.evaluate(kSeatsScript), "{}");

  page.evaluate(
      "document.getElementById('login-user').value = 'fa2';"
      "document.getElementById('login-password').value = 'crew-password';"
      "document.getElementById('login-submit').click(); true");
  const auto seats = [&] { return json::parse(page.evaluate(kSeatsScript).get<std::string>()); };
  ASSERT_TRUE(wait_page("(() => { const m = " + std::string(kSeatsScript) +
                            "; const s = JSON.parse(m); return s['1A'] === 'auto' && "
                            "s['1B'] === 'auto' && s['1C'] === 'auto'; })()",
                        milliseconds(40'000)))
      << page.evaluate(kSeatsScript) << "\n"
      << panel_->output();
  EXPECT_EQ(seats()["2A"], "unknown");  // in the seat map, never heard by the hub
  EXPECT_EQ(page.evaluate("document.querySelector('[data-seat=\"1A\"]').tagName"), "BUTTON");
  EXPECT_EQ(page.evaluate("document.getElementById('summary').dataset.lockout"), "off");

  // The crew presses "Lockout on": the seats lock, and the stream brings it to the page.
  page.evaluate("document.getElementById('lockout-on').click(); true");
  ASSERT_TRUE(wait_page("(() => { const s = JSON.parse(" + std::string(kSeatsScript) +
                            "); return s['1A'] === 'locked' && s['1B'] === 'locked' && "
                            "s['1C'] === 'locked'; })()",
                        milliseconds(30'000)))
      << page.evaluate(kSeatsScript);
  EXPECT_EQ(page.evaluate("document.getElementById('summary').dataset.lockout"), "on");
  EXPECT_NE(page.evaluate("document.getElementById('summary').textContent")
                .get<std::string>()
                .find("LOCKOUT ON (turbulence)"),
            std::string::npos);

  // One seat in detail, from the same live view.
  page.evaluate("document.querySelector('[data-seat=\"1B\"]').click(); true");
  EXPECT_TRUE(wait_page("document.querySelector('[data-detail=\"1B\"]')?.dataset.mode === 'locked'",
                        milliseconds(10'000)))
      << page.evaluate("document.getElementById('seat-detail').innerText");
  EXPECT_EQ(page.evaluate("document.getElementById('seat-h').textContent"), "Seat 1B");

  // What loading the page cost: the document and every resource, as transferred.
  const json bytes = page.evaluate(
      "performance.getEntriesByType('navigation').concat(performance.getEntriesByType('resource'))"
      ".filter(e => !e.name.includes('/api/'))"
      ".reduce((n, e) => n + (e.transferSize || e.encodedBodySize || 0), 0)");
  ASSERT_TRUE(bytes.is_number()) << bytes;
  EXPECT_GT(bytes.get<double>(), 10'000);
  EXPECT_LT(bytes.get<double>(), 300'000);  // the requirement's budget
  RecordProperty("page_bytes", std::to_string(bytes.get<long>()));
  std::printf("page bytes transferred: %ld\n", bytes.get<long>());
}

}  // namespace
}  // namespace panel_test
