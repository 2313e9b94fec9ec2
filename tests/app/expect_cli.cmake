# Runs one groundeye command line and checks its exit code and output, for the CLI tests.
#   cmake -DCMD=<;-list> -DEXPECT_RC=<n> [-DEXPECT=<regex>] [-DEXPECT_FILE=<path>
#         [-DEXPECT_FILE_MATCHES=<regex>]] -P expect_cli.cmake
# The output checked is stdout and stderr together; EXPECT_FILE_MATCHES checks the written
# file, its newlines read as spaces.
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
if(DEFINED EXPECT_FILE_MATCHES)
  file(READ "${EXPECT_FILE}" content)
  string(REPLACE "\n" " " content "${content}")  # one line: the regex needs no newlines
  if(NOT content MATCHES "${EXPECT_FILE_MATCHES}")
    message(FATAL_ERROR "${EXPECT_FILE} does not match '${EXPECT_FILE_MATCHES}'\n--- file ---\n${content}")
  endif()
endif()
message(STATUS "ok: exit ${rc}")
