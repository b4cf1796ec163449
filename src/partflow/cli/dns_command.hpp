// `partflow dns CONFIG.toml [--out DIR] [--realisations N]`: one particle-resolved DNS case (or N
// realisations of a random one, averaged)
// (src/partflow/dns/, keys in docs/dns.md). Registered by cli/main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <string>

namespace partflow {

struct DnsCommandOptions {
  std::string config_path, out_dir = "partflow-dns", resume_dir;
  std::int64_t stop_at_step = 0;
  bool quiet = false, force = false;
  int threads = 0;
  int realisations = 0;  // > 0: that many random realisations (seeds seed, seed + 1, ...), mean and error over them
};

struct DnsCommand {
  CLI::App* app = nullptr;
  std::shared_ptr<DnsCommandOptions> options;
  bool parsed() const { return app && app->parsed(); }
  /// Exit code: 0 done, 1 failed while running, 2 bad input, 3 interrupted.
  int run() const;
};

DnsCommand add_dns_command(CLI::App& app);

}  // namespace partflow
