# Attacks on a real cabin: cabin-intruder (an attacker with the Fast DDS API and the project's
# generated types) against cabin-hub and seat-agents, each attack first shown working on an
# --insecure cabin. Label "security"; they need root only for the traffic capture.
seat_add_executable(cabin-intruder
  SOURCES cabin_intruder_main.cpp
  DEPS cabin_dds seat_pki CLI11::CLI11)

seat_add_test(security_test
  SOURCES security_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS security
  TIMEOUT 180)
target_compile_definitions(security_test PRIVATE
  SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>"
  SEAT_AGENT="$<TARGET_FILE:seat-agent>"
  CABIN_HUB="$<TARGET_FILE:cabin-hub>"
  CABIN_CTL="$<TARGET_FILE:cabin-ctl>"
  CABIN_PKI="$<TARGET_FILE:cabin-pki>"
  CABIN_INTRUDER="$<TARGET_FILE:cabin-intruder>"
  CABIN_DDS_PROFILES="${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml")
add_dependencies(security_test seat-board-sim seat-agent cabin-hub cabin-ctl cabin-pki
                 cabin-intruder)
seat_test_needs(security seat-board-sim seat-agent cabin-hub cabin-ctl cabin-pki cabin-intruder)
