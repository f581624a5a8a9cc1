# The DDS link's parts, without DDS: what the seat checks of the hub's samples.
seat_add_test(cabin_link_checks_test
  SOURCES dds_link_checks_test.cpp
  DEPS seat_cabin_link cabin_dds
  LABELS unit)
target_include_directories(cabin_link_checks_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)

# The outbox file: damage kept aside and reported, never silently lost.
seat_add_test(outbox_test
  SOURCES outbox_test.cpp
  DEPS seat_cabin_link cabin_dds seat_common
  LABELS unit)
target_include_directories(outbox_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)

# The control socket's request lines, without the socket.
seat_add_test(cabin_link_local_test
  SOURCES local_link_test.cpp
  DEPS seat_cabin_link
  LABELS unit)

# The control socket's requests read and screened, without the socket or the agent.
seat_add_test(agent_request_test
  SOURCES agent_request_test.cpp
  DEPS seat_agent_request
  LABELS unit)
