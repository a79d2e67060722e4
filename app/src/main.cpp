// The `ftsim` executable: everything happens in runCli (cli.cpp).
#include <iostream>

#include "ftsim/app/cli.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return ftsim::app::runCli(args, std::cout, std::cerr);
}
