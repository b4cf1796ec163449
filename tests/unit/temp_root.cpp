// Every test process of the unit, DNS and validation executables works in
// its own temporary root: before the first test TMPDIR points at a fresh
// directory TMP/partflow_tests_<pid>_XXXXXX, so std::filesystem::
// temp_directory_path(), mkdtemp and every partflow process a test starts
// write there, and the whole root is removed when the tests of the process
// end, passed or failed (docs/testing.md). PARTFLOW_KEEP_TEST_TMP=1 keeps
// it and prints where it is, to look at a failure. A test killed by its
// timeout leaves its root behind (nothing runs after SIGKILL).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace {

class TempRoot : public ::testing::Environment {
 public:
  void SetUp() override {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl =
        std::string(base && *base ? base : "/tmp") + "/partflow_tests_" + std::to_string(getpid()) + "_XXXXXX";
    if (!mkdtemp(tmpl.data())) {
      std::fprintf(stderr, "temp_root: cannot create %s; the tests use TMPDIR as it is\n", tmpl.c_str());
      return;
    }
    root_ = tmpl;
    setenv("TMPDIR", root_.c_str(), 1);
  }
  void TearDown() override {
    if (root_.empty()) return;
    const char* keep = std::getenv("PARTFLOW_KEEP_TEST_TMP");
    if (keep && std::string(keep) == "1") {
      std::fprintf(stderr, "temp_root: kept %s (PARTFLOW_KEEP_TEST_TMP=1)\n", root_.c_str());
      return;
    }
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }

 private:
  std::string root_;
};

[[maybe_unused]] ::testing::Environment* const temp_root = ::testing::AddGlobalTestEnvironment(new TempRoot);

}  // namespace
