# Runs one groundeye command line and checks its exit code and output, for the CLI tests.
#   cmake -DCMD=<;-list> -DEXPECT_RC=<n> [-DEXPECT=<regex>] [-DEXPECT_FILE=<path>] -P expect_cli.cmake
# The output checked is stdout and stderr together.
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(NOT rc STREQUAL EXPECT_RC)
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_RC}\n--- output ---\n${all}")
endif()
if(DEFINED EXPECT AND NOT all MATCHES "${EXPECT}")
  message(FATAL_ERROR "output does not match '${EXPECT}'\n--- output ---\n${all}")
endif()
if(DEFINED EXPECT_FILE AND NOT EXISTS "${EXPECT_FILE}")
  message(FATAL_ERROR "expected file ${EXPECT_FILE} was not written\n--- output ---\n${all}")
endif()
message(STATUS "ok: exit ${rc}")
