// Run the partflow binary as a user would, through the shell, and capture
// its exit code and output (stdout and stderr together).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace partflow::test_support {

struct BinaryResult {
  int exit_code;       // -1 if it did not exit normally
  std::string output;  // stdout and stderr
};

/// `prefix` goes before the binary on the command line: environment
/// assignments ("OMP_WAIT_POLICY=passive") or a "cd DIR &&".
inline BinaryResult run_binary(const std::string& args, const std::string& prefix = "") {
  const std::string cmd = prefix + " " + std::string(PARTFLOW_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace partflow::test_support
