#pragma once
// A scratch path that no other test can be using at the same time: ctest runs every test
// as its own process in parallel, and the sanitizer and cross tiers of one CI run (or two
// CI runs on one machine) share ::testing::TempDir(). A fixed name there lets one test's
// clean-up delete the files another is reading (the RobotCalibrationKey failure).

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>

namespace ge::test {

// TempDir()/ge_<stem>_<suite>.<test>_<pid>. Nothing is created; the caller removes what it
// makes there.
inline std::filesystem::path unique_temp_path(std::string_view stem) {
  // A stream, not std::string operator+: GCC 12 at -O3 (the cross tiers) warns a false
  // -Wrestrict inside the inlined concatenation.
  std::ostringstream n;
  n << "ge_" << stem;
  if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info()) {
    n << '_' << info->test_suite_name() << '.' << info->name();
  }
  n << '_' << ::getpid();
  std::string name = n.str();
  for (char& c : name) {
    if (c == '/') c = '_';  // parameterised test names ("Suite/Param.Name/0")
  }
  return std::filesystem::path(::testing::TempDir()) / name;
}

}  // namespace ge::test
