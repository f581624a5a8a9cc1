# The whole cabin as processes (hub, agents, board simulators) on the shipped flight scenarios.
find_package(OpenSSL 3 REQUIRED)
seat_add_test(cabin_test
  SOURCES cabin_test.cpp
  DEPS nlohmann_json::nlohmann_json Boost::boost OpenSSL::SSL OpenSSL::Crypto Threads::Threads
  LABELS cabin
  TIMEOUT 400)
# The panel's HTTPS client (--panel).
target_include_directories(cabin_test PRIVATE ${PROJECT_SOURCE_DIR}/cabin-panel/tests)
target_compile_definitions(cabin_test PRIVATE
  CABIN_SIM="$<TARGET_FILE:cabin-sim>"
  CABIN_SCENARIOS="${PROJECT_SOURCE_DIR}/config/cabin-scenarios")
add_dependencies(cabin_test cabin-sim)

# The cabin with the hub and each seat on a host of its own (network namespaces; root).
seat_add_test(hosts_cabin_test
  SOURCES hosts_cabin_test.cpp
  DEPS cabin_sim_hosts nlohmann_json::nlohmann_json
  LABELS hosts
  TIMEOUT 600)
target_compile_definitions(hosts_cabin_test PRIVATE
  CABIN_SIM="$<TARGET_FILE:cabin-sim>"
  CABIN_SCENARIOS="${PROJECT_SOURCE_DIR}/config/cabin-scenarios")
add_dependencies(hosts_cabin_test cabin-sim)
