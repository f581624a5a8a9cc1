# The Debian packages made from this build tree (packaging/CMakeLists.txt): cpack builds them, then
# their file lists, lintian, the units under systemd-analyze, and the binaries run from a
# throwaway root they were installed into. Needs dpkg-dev, lintian and systemd (install-deps.sh)
# and root (dpkg --root, the service users in that root).
#
# In CI this packages the asan tree (the binaries CI has built anyway: a release tree of its own
# would cost the stage about 20 minutes on 2 cores); those binaries look for their data in the
# source tree, since that tree is not configured with SEAT_INSTALLED_PATHS. scripts/package.sh
# runs the same checks on the release tree it builds for packaging, where no installed binary may
# name the source tree.
set(check ${CMAKE_CURRENT_SOURCE_DIR}/check-packages.sh)
set(debs ${CMAKE_CURRENT_BINARY_DIR}/debs)
if(SEAT_INSTALLED_PATHS)
  set(source_tree ${PROJECT_SOURCE_DIR})
else()
  set(source_tree "")
endif()

add_test(NAME packaging.build COMMAND ${check} build ${debs} ${CMAKE_BINARY_DIR})
set_tests_properties(packaging.build PROPERTIES FIXTURES_SETUP debs LABELS packaging TIMEOUT 900)
foreach(step contents lintian units)
  add_test(NAME packaging.${step} COMMAND ${check} ${step} ${debs})
  set_tests_properties(packaging.${step} PROPERTIES FIXTURES_REQUIRED debs LABELS packaging
                                                    TIMEOUT 600)
endforeach()
add_test(NAME packaging.install COMMAND ${check} install ${debs} ${source_tree})
set_tests_properties(packaging.install PROPERTIES FIXTURES_REQUIRED debs LABELS packaging
                                                  TIMEOUT 300)

get_property(packaged GLOBAL PROPERTY SEAT_PACKAGED_EXECUTABLES)
seat_test_needs(packaging ${packaged})
