# The pure core, fed by values and a clock.
foreach(t accounts sessions rate_limiter cabin_view actions live_seats)
  seat_add_test(panel_${t}_test
    SOURCES ${t}_test.cpp
    DEPS cabin_panel_core
    LABELS unit
    PREFIX "panel.")
endforeach()

# cabin-panel as a process before a real hub and seats (loopback DDS, each test its own domain).
seat_add_test(panel_process_test
  SOURCES panel_process_test.cpp
  DEPS cabin_proto Boost::boost OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json
       Threads::Threads
  LABELS dds
  PREFIX "panel.")
target_compile_definitions(panel_process_test PRIVATE
  SEAT_AGENT="$<TARGET_FILE:seat-agent>"
  SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>"
  CABIN_HUB="$<TARGET_FILE:cabin-hub>"
  CABIN_CTL="$<TARGET_FILE:cabin-ctl>"
  CABIN_FAKE_SEAT="$<TARGET_FILE:cabin-fake-seat>"
  CABIN_PANEL="$<TARGET_FILE:cabin-panel>"
  CABIN_DDS_PROFILES="${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml")
add_dependencies(panel_process_test seat-agent seat-board-sim cabin-hub cabin-ctl cabin-fake-seat
                 cabin-panel)
seat_test_needs(dds seat-agent seat-board-sim cabin-hub cabin-ctl cabin-fake-seat cabin-panel)

# The page in Debian's chromium, headless, over the DevTools protocol (label panel).
seat_add_test(panel_browser_test
  SOURCES panel_browser_test.cpp
  DEPS cabin_proto Boost::boost OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json
       Threads::Threads
  LABELS panel
  TIMEOUT 240
  PREFIX "panel.")
target_compile_definitions(panel_browser_test PRIVATE
  SEAT_AGENT="$<TARGET_FILE:seat-agent>"
  SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>"
  CABIN_HUB="$<TARGET_FILE:cabin-hub>"
  CABIN_CTL="$<TARGET_FILE:cabin-ctl>"
  CABIN_FAKE_SEAT="$<TARGET_FILE:cabin-fake-seat>"
  CABIN_PANEL="$<TARGET_FILE:cabin-panel>"
  CABIN_DDS_PROFILES="${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml")
add_dependencies(panel_browser_test cabin-hub cabin-ctl cabin-fake-seat cabin-panel seat-agent
                 seat-board-sim)
seat_test_needs(panel cabin-hub cabin-ctl cabin-fake-seat cabin-panel seat-agent seat-board-sim)
