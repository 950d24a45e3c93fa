// hil: the operator's command line for the GCMG testbed.
#include "run_command.hpp"

#include "hil/tools/analyze_command.hpp"

#include <cstdio>
#include <string>

namespace {
void usage(FILE* f) {
  std::fprintf(f,
               "usage: hil COMMAND [ARGS]\n"
               "commands:\n"
               "  run SCENARIO.yaml      run a scenario through plant, controller and gateway\n"
               "                         (hil run --help for options)\n"
               "  analyze SCENARIO.yaml  Jacobian, singular values, manipulability, singularity type\n"
               "                         and controllability of a gimbal configuration (--help)\n");
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "run") return hil::tools::run_command(argc - 2, argv + 2);
  if (cmd == "analyze") return hil::tools::analyze_command(argc - 2, argv + 2);
  if (cmd == "-h" || cmd == "--help" || cmd == "help") {
    usage(stdout);
    return 0;
  }
  std::fprintf(stderr, "hil: unknown command '%s'\n", cmd.c_str());
  usage(stderr);
  return 2;
}
