# The install layout and the Debian packages (CPack, DEB generator): docs/deployment.md.
#
#   package              component  what
#   smart-seat-common    common     the cabin network's DDS profiles (/usr/share/smart-seat/)
#   smart-seat-agent     seat       the seat computer: seat-agent, seat-agent-ctl, seat-link, the
#                                   seat-agent@ unit, its user, /etc/smart-seat/seat-agent.json
#   smart-seat-cabin     cabin      the cabin server: cabin-hub, cabin-ctl, cabin-pki,
#                                   cabin-discovery-server, cabin-panel and its page,
#                                   gate-sync (the aircraft's end of the gate link), their units
#                                   and users, /etc/smart-seat/cabin-hub.json
#   smart-seat-tools     tools      engineers and simulators: seat-lab, seat-board-sim, cabin-sim,
#                                   cabin-seat-swarm, cabin-sim's flight scenarios
#   smart-seat-ground    ground     the ground: fleet-server (the gate link's ground end),
#                                   fleet-ctl, the fleet-server unit and its user
#
# Executables join a package by seat_add_executable(... COMPONENT c); data files by install() in
# their part (proto: the profiles; cabin-sim: the scenarios). The rest is here. Dependencies on
# shared libraries come from the binaries (dpkg-shlibdeps); the ones between the packages and on
# systemd are declared.
#
# scripts/package.sh builds them from a clean release tree with SEAT_INSTALLED_PATHS=ON, so the
# binaries look for their data where the packages put it; tests/packaging/ checks them.

set(SEAT_CONF_DIR /etc/smart-seat)
# Debian 12 keeps units in /lib (not yet /usr/lib) and sysusers.d files in /usr/lib.
set(SEAT_SYSTEMD_UNIT_DIR /lib/systemd/system CACHE PATH "where the packages put systemd units")
set(SEAT_SYSUSERS_DIR /usr/lib/sysusers.d CACHE PATH "where the packages put sysusers.d files")
if(SEAT_INSTALLED_PATHS AND NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  message(WARNING "SEAT_INSTALLED_PATHS with CMAKE_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX}: the "
                  "packages install into /usr, where these binaries will not look")
endif()

set(package_common smart-seat-common)
set(package_seat smart-seat-agent)
set(package_cabin smart-seat-cabin)
set(package_tools smart-seat-tools)
set(package_ground smart-seat-ground)
set(docs ${PROJECT_SOURCE_DIR}/docs)

# Every package: its copyright and changelog (gzip -n: the same bytes from every build).
set(changelog ${CMAKE_CURRENT_BINARY_DIR}/changelog)
set(VERSION ${PROJECT_VERSION})
configure_file(debian/changelog.in ${changelog} @ONLY)
execute_process(COMMAND gzip -9nf ${changelog} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "gzip of the packages' changelog failed")
endif()
foreach(component common seat cabin tools ground)
  set(doc ${CMAKE_INSTALL_DATADIR}/doc/${package_${component}})
  install(FILES debian/copyright ${changelog}.gz DESTINATION ${doc} COMPONENT ${component})
endforeach()

# Maintainer scripts: the service's user (sysusers.d) and a daemon-reload.
function(seat_package_scripts component sysusers)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${component})
  set(PACKAGE ${package_${component}})
  set(SYSUSERS ${sysusers})
  configure_file(debian/postinst.in ${dir}/postinst @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                  WORLD_READ WORLD_EXECUTE)
  configure_file(debian/postrm.in ${dir}/postrm @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                  WORLD_READ WORLD_EXECUTE)
  set(${component}_control_extra ${dir}/postinst ${dir}/postrm PARENT_SCOPE)
endfunction()

# The seat computer.
set(doc_seat ${CMAKE_INSTALL_DATADIR}/doc/${package_seat})
install(FILES systemd/seat-agent@.service DESTINATION ${SEAT_SYSTEMD_UNIT_DIR} COMPONENT seat)
install(FILES sysusers/smart-seat-agent.conf DESTINATION ${SEAT_SYSUSERS_DIR} COMPONENT seat)
install(FILES etc/seat-agent.json DESTINATION ${SEAT_CONF_DIR} COMPONENT seat)
install(FILES ${PROJECT_SOURCE_DIR}/config/seat-agent.example.json udev/70-smart-seat-boards.rules
        DESTINATION ${doc_seat}/examples COMPONENT seat)
install(FILES ${docs}/deployment.md ${docs}/seat-agent.md DESTINATION ${doc_seat} COMPONENT seat)
seat_package_scripts(seat smart-seat-agent.conf)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/seat/conffiles "${SEAT_CONF_DIR}/seat-agent.json\n")
list(APPEND seat_control_extra ${CMAKE_CURRENT_BINARY_DIR}/seat/conffiles)

# The cabin server.
set(doc_cabin ${CMAKE_INSTALL_DATADIR}/doc/${package_cabin})
install(FILES systemd/cabin-hub.service systemd/cabin-panel.service systemd/gate-sync.service
        DESTINATION ${SEAT_SYSTEMD_UNIT_DIR} COMPONENT cabin)
install(FILES sysusers/smart-seat-cabin.conf DESTINATION ${SEAT_SYSUSERS_DIR} COMPONENT cabin)
install(FILES etc/cabin-hub.json DESTINATION ${SEAT_CONF_DIR} COMPONENT cabin)
install(FILES ${PROJECT_SOURCE_DIR}/config/cabin-hub.example.json
        DESTINATION ${doc_cabin}/examples COMPONENT cabin)
install(FILES ${docs}/deployment.md ${docs}/cabin-hub.md ${docs}/cabin-pki.md
              ${docs}/cabin-panel.md ${docs}/fleet.md
        DESTINATION ${doc_cabin} COMPONENT cabin)
seat_package_scripts(cabin smart-seat-cabin.conf)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cabin/conffiles "${SEAT_CONF_DIR}/cabin-hub.json\n")
list(APPEND cabin_control_extra ${CMAKE_CURRENT_BINARY_DIR}/cabin/conffiles)

# The ground.
install(FILES systemd/fleet-server.service DESTINATION ${SEAT_SYSTEMD_UNIT_DIR} COMPONENT ground)
install(FILES sysusers/smart-seat-ground.conf DESTINATION ${SEAT_SYSUSERS_DIR} COMPONENT ground)
install(FILES ${docs}/deployment.md ${docs}/fleet.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${package_ground} COMPONENT ground)
seat_package_scripts(ground smart-seat-ground.conf)

# The engineers' tools.
install(FILES ${docs}/cabin-sim.md ${docs}/simulator.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${package_tools} COMPONENT tools)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME smart-seat)
set(CPACK_PACKAGE_VENDOR "Smart seat engineering")
set(CPACK_PACKAGE_CONTACT "Smart seat engineering <seat-eng@smart-seat.example>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/packages)
set(CPACK_STRIP_FILES ON)  # debug symbols stay in the build tree
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL common seat cabin tools ground)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(same "(= ${PROJECT_VERSION})")
set(CPACK_DEBIAN_COMMON_PACKAGE_NAME ${package_common})
set(CPACK_DEBIAN_COMMON_PACKAGE_ARCHITECTURE all)
set(CPACK_COMPONENT_COMMON_DESCRIPTION
    "smart seat: the cabin network's DDS profiles
The Fast DDS XML profiles (QoS, transports) every node of the smart seat
cabin network loads: the seat agents, the cabin hub and the tools.")

set(CPACK_DEBIAN_SEAT_PACKAGE_NAME ${package_seat})
set(CPACK_DEBIAN_SEAT_PACKAGE_DEPENDS "${package_common} ${same}, systemd")
set(CPACK_DEBIAN_SEAT_PACKAGE_CONTROL_EXTRA ${seat_control_extra})
set(CPACK_COMPONENT_SEAT_DESCRIPTION
    "smart seat: the seat computer's agent and its tools
seat-agent reads a passenger seat's pressure mat and air-spring boards over a
serial line, reshapes the lumbar air-springs (ALAS) under a safety supervisor
and reports to the cabin hub over DDS. seat-agent-ctl is its local control and
seat-link the technician's serial tool. Runs as seat-agent@<seat id>.service.")

set(CPACK_DEBIAN_CABIN_PACKAGE_NAME ${package_cabin})
set(CPACK_DEBIAN_CABIN_PACKAGE_DEPENDS "${package_common} ${same}, systemd")
set(CPACK_DEBIAN_CABIN_PACKAGE_CONTROL_EXTRA ${cabin_control_extra})
set(CPACK_COMPONENT_CABIN_DESCRIPTION
    "smart seat: the cabin server's hub and its tools
cabin-hub keeps the cabin's flight phase, lockouts, cabin pressure, passenger
profiles and maintenance history (SQLite) and commands every seat over DDS.
cabin-ctl is the crew's and technicians' command line, cabin-panel their
browser panel over HTTPS, cabin-pki makes the cabin network's DDS Security
files, cabin-discovery-server is the cabin's second discovery server. Runs as
cabin-hub.service and cabin-panel.service; gate-sync.service sends what the
hub stored to the ground.")

set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME ${package_tools})
# cabin-sim starts the real hub, agents, PKI and discovery server.
set(CPACK_DEBIAN_TOOLS_PACKAGE_DEPENDS "${package_seat} ${same}, ${package_cabin} ${same}")
set(CPACK_COMPONENT_TOOLS_DESCRIPTION
    "smart seat: engineers' tools and simulators
seat-lab (the bench in simulated time), seat-board-sim (a simulated seat's
boards on a pseudo-terminal), cabin-sim (a whole simulated cabin flying a
flight, with its scenarios) and cabin-seat-swarm (many light seats).")

set(CPACK_DEBIAN_GROUND_PACKAGE_NAME ${package_ground})
set(CPACK_DEBIAN_GROUND_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_GROUND_PACKAGE_CONTROL_EXTRA ${ground_control_extra})
set(CPACK_COMPONENT_GROUND_DESCRIPTION
    "smart seat: the fleet server on the ground
fleet-server is the ground's end of the gate link: aircraft send what their
cabins stored over HTTPS with mutual TLS, and it keeps it in PostgreSQL,
exactly once. fleet-ctl is the maintenance organisation's queries over the
fleet. Runs as fleet-server.service.")

include(CPack)

# What the packages need built (cpack installs, it does not build): scripts/package.sh builds it.
get_property(packaged GLOBAL PROPERTY SEAT_PACKAGED_EXECUTABLES)
add_custom_target(seat-packaged)
add_dependencies(seat-packaged ${packaged})
