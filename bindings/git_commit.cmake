# Writes OUTPUT, a header defining RINGSIM_GIT_COMMIT as `git describe` of SOURCE says now ("unknown" outside a
# git checkout). Run at every build, so an incremental rebuild records the commit it is built from; the header is
# rewritten only when that changes, so nothing recompiles otherwise.
execute_process(
  COMMAND git describe --always --dirty --abbrev=12
  WORKING_DIRECTORY "${SOURCE}"
  OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT commit)
  set(commit "unknown")
endif()
set(text "#pragma once\n#define RINGSIM_GIT_COMMIT \"${commit}\"\n")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUTPUT}" "${text}")
endif()
