// Shared by the dns tests: run a case from TOML text to its end (the solver is kept for
// measurements on the final state), and run the partflow binary.
#pragma once

#include <cstdlib>
#include <memory>
#include <string>

#include "partflow/dns/run.hpp"

namespace partflow::dns {

struct CaseRun {
  DnsConfig cfg;
  DnsCase cs;
  std::unique_ptr<Solver> solver;
  Integration run;
};

inline CaseRun run_case(const std::string& toml, const std::string& source) {
  CaseRun r;
  r.cfg = load_dns_config(toml, source);
  r.cs = make_case(r.cfg);
  r.solver = std::make_unique<Solver>(r.cs.grid, r.cs.spheres, r.cs.settings);
  const FlowStatistics stats(*r.solver);
  r.run = integrate(r.cfg, *r.solver, stats);
  return r;
}

#ifdef PARTFLOW_BINARY
/// Exit code of `partflow ARGS` (output discarded).
inline int run_partflow(const std::string& args) {
  const int rc = std::system((std::string(PARTFLOW_BINARY) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
#endif

}  // namespace partflow::dns
