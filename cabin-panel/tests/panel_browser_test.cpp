// The panel's page in a real browser: Debian's chromium, headless, driven over the DevTools
// protocol against cabin-panel before a real hub with three seats. A crew member logs in
// through the page's form; the seat elements appear with data-seat / data-mode; the lockout
// button is pressed and the seats' data-mode changes to "locked" from the live stream. Also the
// bytes the page took to load (the figure in docs/benchmarks.md). A real seat's detail: its
// live pressure map drawn on the page (the canvas's pixels read back), and the API's map.
// Screenshots of the seat map and of the seat's detail go to panel-screenshots/ in the test's
// working directory.
#include <gtest/gtest.h>
#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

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

// A page's value, waited for (bounded): false while the page navigates or the value is not true.
bool wait_page(DevTools& page, const std::string& expression, milliseconds limit) {
  return test_support::wait_until(
      [&] {
        try {
          return page.evaluate(expression) == json(true);
        } catch (const std::exception&) {
          return false;  // navigating: no context yet
        }
      },
      limit, milliseconds(200));
}

std::string base64_decode(const std::string& text) {
  std::string out(text.size() / 4 * 3 + 3, '\0');
  const int n = EVP_DecodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(text.data()),
                                static_cast<int>(text.size()));
  if (n < 0) return {};
  std::size_t pad = 0;
  for (std::size_t i = text.size(); i > 0 && text[i - 1] == '='; --i) ++pad;
  out.resize(static_cast<std::size_t>(n) - pad);
  return out;
}

// A PNG of the element matched by `selector` (its box on the page), into dir/name.
std::string screenshot(DevTools& page, const std::string& selector, const std::string& dir,
                       const std::string& name) {
  const json box = page.evaluate("(() => { const r = document.querySelector('" + selector +
                                 "').getBoundingClientRect(); return {x: r.x + scrollX, y: r.y "
                                 "+ scrollY, width: r.width, height: r.height}; })()");
  const json shot = page.command("Page.captureScreenshot", {{"format", "png"},
                                                            {"captureBeyondViewport", true},
                                                            {"clip",
                                                             {{"x", box["x"]},
                                                              {"y", box["y"]},
                                                              {"width", box["width"]},
                                                              {"height", box["height"]},
                                                              {"scale", 1}}}});
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << base64_decode(shot.at("data").get<std::string>());
  return path;
}

// Logs the crew member fa2 in through the page's form.
void log_in_through_the_form(DevTools& page) {
  page.evaluate(
      "document.getElementById('login-user').value = 'fa2';"
      "document.getElementById('login-password').value = 'crew-password';"
      "document.getElementById('login-submit').click(); true");
}

TEST_F(PanelBrowser, SeatElementsAppearAndFollowTheLockout) {
  start_cabin(70);
  Chromium chromium(dir_ + "/chromium-profile");
  DevTools page(chromium.port(), chromium.browser_path());
  page.open("https://127.0.0.1:" + std::to_string(port_) + "/");

  const auto wait_page = [&](const std::string& expression, milliseconds limit) {
    return panel_test::wait_page(page, expression, limit);
  };
  ASSERT_TRUE(
      wait_page("!!document.getElementById('login-view') && "
                "!document.getElementById('login-view').hidden",
                milliseconds(30'000)))
      << chromium.output();
  // Before logging in, the page shows no seat (the API refused it).
  EXPECT_EQ(page.evaluate(kSeatsScript), "{}");

  log_in_through_the_form(page);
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

// The distinct colours of the heat map's cells and of its scale, read back from the canvas.
constexpr const char* kHeatMapColours = R"((() => {
  const c = document.getElementById('heatmap');
  if (!c) return null;
  const g = c.getContext('2d');
  const count = (x, y, w, h) => {
    const d = g.getImageData(x, y, w, h).data;
    const seen = new Set();
    for (let i = 0; i < d.length; i += 4) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    return seen.size;
  };
  const cols = 6, rows = 12, cell = 24;
  return {map: count(0, 1, cols * cell, rows * cell), scale: count(cols * cell + 8, 1, 14, rows * cell),
          width: c.width, height: c.height};
})())";

TEST_F(PanelBrowser, ARealSeatsDetailCarriesAndDrawsItsLivePressureMap) {
  start_cabin(71, {}, /*real_seat=*/true);
  const Login crew = login("fa2");

  // The API: the seat's own map once the panel has read one (the seat sends one a second).
  json detail;
  ASSERT_TRUE(wait_for_seat(
      crew, "1C",
      [](const json& d) {
        return d.contains("pressure_map") && d.contains("comfort") &&
               d["comfort"].value("occupied", false);
      },
      &detail))
      << detail.dump() << "\n"
      << panel_->output();
  const json& map = detail["pressure_map"];
  EXPECT_EQ(map["rows"], 12);
  EXPECT_EQ(map["cols"], 6);
  ASSERT_EQ(map["kpa"].size(), 72U);
  EXPECT_GE(map["age_ms"].get<double>(), 0);
  EXPECT_EQ(map["regions"].size(), 72U);
  // An occupied seat: a back pressing 1..60 kPa on a good part of the mat, none below zero.
  int loaded = 0;
  double max_kpa = 0;
  for (const json& v : map["kpa"]) {
    const double kpa = v.get<double>();
    EXPECT_GE(kpa, 0.0);
    EXPECT_LE(kpa, 60.0);
    loaded += kpa > 0.5 ? 1 : 0;
    max_kpa = std::max(max_kpa, kpa);
  }
  EXPECT_GE(loaded, 15) << map.dump();
  EXPECT_GT(max_kpa, 2.0);
  EXPECT_DOUBLE_EQ(map["max_kpa"].get<double>(), max_kpa);
  const json& comfort = detail["comfort"];
  double shares = 0;
  for (const auto& [region, share] : comfort["region_share"].items()) shares += share.get<double>();
  EXPECT_NEAR(shares, 1.0, 0.05) << comfort.dump();
  EXPECT_GE(comfort["brd_pct"].get<double>(), 0.0);
  EXPECT_TRUE(comfort["air_spring_kpa"].contains("lower"));
  std::printf("seat 1C: max %.2f kPa, %d of 72 cells above 0.5 kPa, BRD %.1f %%\n", max_kpa, loaded,
              comfort["brd_pct"].get<double>());

  // A fake seat publishes no map: its detail has none. An unknown seat: 404.
  const Reply fake = https().request("GET", "/api/seats/1A", "", {{"Cookie", crew.cookie}});
  EXPECT_EQ(fake.status, 200);
  EXPECT_FALSE(fake.json().contains("pressure_map"));
  const Reply unknown = https().request("GET", "/api/seats/9Z", "", {{"Cookie", crew.cookie}});
  EXPECT_EQ(unknown.status, 404);
  EXPECT_EQ(unknown.json().value("error", std::string()), "unknown_seat");

  // The page: the seat map, then 1C's detail with its heat map drawn, not blank.
  Chromium chromium(dir_ + "/chromium-profile");
  DevTools page(chromium.port(), chromium.browser_path());
  page.open("https://127.0.0.1:" + std::to_string(port_) + "/");
  page.command("Emulation.setDeviceMetricsOverride",
               {{"width", 1100}, {"height", 1400}, {"deviceScaleFactor", 1}, {"mobile", false}});
  ASSERT_TRUE(wait_page(page, "!!document.getElementById('login-form')", milliseconds(30'000)));
  ASSERT_TRUE(
      wait_page(page, "!document.getElementById('login-view').hidden", milliseconds(30'000)));
  log_in_through_the_form(page);
  ASSERT_TRUE(wait_page(page,
                        "document.querySelector('[data-seat=\"1C\"]')?.dataset.mode === 'auto'",
                        milliseconds(40'000)));
  const std::string shots = std::filesystem::current_path().string() + "/panel-screenshots";
  const std::string seat_map = screenshot(page, ".columns", shots, "panel-seat-map.png");
  page.evaluate("document.querySelector('[data-seat=\"1C\"]').click(); true");
  ASSERT_TRUE(wait_page(page, "!!document.getElementById('heatmap')", milliseconds(20'000)))
      << page.evaluate("document.getElementById('seat-detail').innerText");
  const json colours = page.evaluate(kHeatMapColours);
  ASSERT_TRUE(colours.is_object()) << colours;
  EXPECT_GE(colours["map"].get<int>(), 6) << colours;     // cells of several pressures, outlines
  EXPECT_GE(colours["scale"].get<int>(), 20) << colours;  // the scale's gradient
  const std::string text =
      page.evaluate("document.getElementById('seat-detail').innerText").get<std::string>();
  EXPECT_NE(text.find("BRD%"), std::string::npos) << text;
  EXPECT_NE(text.find("Air-springs"), std::string::npos) << text;
  EXPECT_NE(text.find("kPa"), std::string::npos) << text;
  const std::string seat_detail = screenshot(page, "#seat-section", shots, "panel-seat-detail.png");
  std::printf("screenshots: %s %s\n", seat_map.c_str(), seat_detail.c_str());
  EXPECT_GT(std::filesystem::file_size(seat_detail), 1000U);
}

}  // namespace
}  // namespace panel_test
