// The `ftsim` executable: everything happens in runCli (cli.cpp).
#include <iostream>

#include "ftsim/rh_proc/cli.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return ftsim::rh_proc::runCli(args, std::cout, std::cerr);
}
