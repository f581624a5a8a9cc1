# cabin-panel: the crew's and technicians' browser panel (docs/cabin-panel.md).
#   cabin_panel_core    pure: accounts and their hashes, sessions and CSRF tokens, the login rate
#                       limiter, the seat layout, the alarms, the pressure trend, the cabin view
#                       built from the hub's status, the actions as control requests, the
#                       seats' latest maps and comfort figures
#   cabin_panel_dds     the panel's reader on the cabin network: every seat's latest pressure map
#                       and comfort figures (a thin adapter over proto's, into live_seats)
#   cabin_panel_server  the HTTPS server (Boost.Beast, OpenSSL), the live stream, the hub's
#                       control socket behind it, the maintenance pages from the hub's database
#   cabin-panel         the process: serve, add-user
#   web/                the page: plain ES modules, no build step, nothing from the internet
find_package(OpenSSL 3 REQUIRED)

seat_add_library(cabin_panel_core
  SOURCES
    src/accounts.cpp
    src/actions.cpp
    src/alarm_book.cpp
    src/cabin_view.cpp
    src/live_seats.cpp
    src/pressure_trend.cpp
    src/rate_limiter.cpp
    src/seat_layout.cpp
    src/sessions.cpp
  DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS seat_common seat_pki OpenSSL::Crypto)

seat_add_library(cabin_panel_dds
  SOURCES src/panel_dds.cpp
  DEPS cabin_panel_core cabin_proto
  PRIVATE_DEPS cabin_dds)

seat_add_library(cabin_panel_server
  SOURCES
    src/maintenance_view.cpp
    src/panel_log.cpp
    src/panel_server.cpp
  DEPS cabin_panel_core cabin_proto
  PRIVATE_DEPS cabin_panel_dds cabin_hub_control seat_common seat_storage seat_pki OpenSSL::SSL OpenSSL::Crypto
               Threads::Threads)

if(SEAT_INSTALLED_PATHS)
  set(CABIN_PANEL_WEB_DIR ${SEAT_FULL_DATA_DIR}/cabin-panel/web)
else()
  set(CABIN_PANEL_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web)
endif()
seat_add_executable(cabin-panel
  SOURCES tools/cabin_panel_main.cpp
  DEPS cabin_panel_server cabin_panel_core cabin_hub_control seat_common CLI11::CLI11
  COMPONENT cabin)
install(DIRECTORY web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/smart-seat/cabin-panel/web
        COMPONENT cabin)
target_compile_definitions(cabin-panel PRIVATE CABIN_PANEL_WEB_DIR="${CABIN_PANEL_WEB_DIR}")

seat_add_tests()
