# Run at every build (cmake -P): writes the commit this tree is at into OUTPUT, and touches the
# file only when the text changed, so a build without a new commit recompiles nothing.
#   -DSOURCE_DIR=... -DOUTPUT=... -DTEMPLATE=... -DVERSION=...
find_package(Git QUIET)
set(SEAT_COMMIT unknown)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE commit
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(rc EQUAL 0 AND commit)
    set(SEAT_COMMIT ${commit})
    # Edits not committed: the binary is not exactly that commit.
    execute_process(COMMAND ${GIT_EXECUTABLE} diff --quiet HEAD --
                    WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE dirty ERROR_QUIET)
    if(NOT dirty EQUAL 0)
      string(APPEND SEAT_COMMIT "-dirty")
    endif()
  endif()
endif()
set(SEAT_VERSION ${VERSION})
configure_file(${TEMPLATE} ${OUTPUT} @ONLY)
