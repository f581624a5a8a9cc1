seat_add_test(fleet_core_test
  SOURCES
    content_test.cpp
    ingest_plan_test.cpp
    profile_merge_test.cpp
    sync_test.cpp
  DEPS fleet_core
  LABELS unit
  PREFIX fleet.)
