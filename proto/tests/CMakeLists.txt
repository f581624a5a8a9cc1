# proto: the IDL types, validation, the DDS adapter and its loopback integration.
# Labels: unit (pure, no sockets), dds (DDS participants on loopback; dds_loopback_test also
# starts dds-probe processes). Each DDS test uses its own domain id (test_domain.hpp).
set(CABIN_DDS_TEST_PROFILES ${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml)

seat_add_test(proto_types_test
  SOURCES proto_types_test.cpp
  DEPS cabin_proto
  LABELS unit)

seat_add_test(proto_roles_test
  SOURCES roles_test.cpp
  DEPS cabin_roles
  LABELS unit)

seat_add_test(proto_validate_test
  SOURCES validate_test.cpp
  DEPS cabin_proto seat_storage
  LABELS unit)

seat_add_test(hub_enums_test
  SOURCES hub_enums_test.cpp
  DEPS cabin_proto cabin_hub_core
  LABELS unit)

seat_add_test(shm_cleanup_test
  SOURCES shm_cleanup_test.cpp
  DEPS cabin_dds
  LABELS unit)

seat_add_test(seat_filter_test
  SOURCES seat_filter_test.cpp
  DEPS cabin_seat_filter
  LABELS unit)

seat_add_test(dds_adapter_test
  SOURCES dds_adapter_test.cpp
  DEPS cabin_dds
  LABELS dds)
target_compile_definitions(dds_adapter_test PRIVATE
  CABIN_DDS_PROFILES="${CABIN_DDS_TEST_PROFILES}")

seat_add_test(dds_loopback_test
  SOURCES dds_loopback_test.cpp
  DEPS cabin_dds
  LABELS dds)
target_compile_definitions(dds_loopback_test PRIVATE
  CABIN_DDS_PROFILES="${CABIN_DDS_TEST_PROFILES}"
  DDS_PROBE="$<TARGET_FILE:dds-probe>")
add_dependencies(dds_loopback_test dds-probe)

# The fan-out benchmark, small, so it keeps working (the real run: 30 readers, 100 rounds).
add_test(NAME dds_fanout_bench.smoke
         COMMAND dds-fanout-bench --readers 3 --rounds 10 --discovery-timeout-ms 20000)
set_tests_properties(dds_fanout_bench.smoke PROPERTIES LABELS dds TIMEOUT 60)
add_test(NAME dds_fanout_bench.smoke_reply_from_thread
         COMMAND dds-fanout-bench --readers 3 --rounds 10 --discovery-timeout-ms 20000
                 --reply-from thread)
set_tests_properties(dds_fanout_bench.smoke_reply_from_thread PROPERTIES LABELS dds TIMEOUT 60)
seat_test_needs(dds dds-fanout-bench)

seat_add_test(dds_discovery_test
  SOURCES dds_discovery_test.cpp
  DEPS cabin_dds
  LABELS dds)
target_compile_definitions(dds_discovery_test PRIVATE
  CABIN_DDS_PROFILES="${CABIN_DDS_TEST_PROFILES}")

# Simple discovery toward the hub with DDS Security (a PKI of its own from pki::init_pki).
seat_add_test(dds_hub_peers_test
  SOURCES dds_hub_peers_test.cpp
  DEPS cabin_dds seat_pki
  LABELS dds)
target_compile_definitions(dds_hub_peers_test PRIVATE
  CABIN_DDS_PROFILES="${CABIN_DDS_TEST_PROFILES}")
