// rt: the command line. Exit status 0 on success, 2 on bad input, 1 on any other failure.
#include <cstdio>
#include <exception>
#include <string>

#include "command_line.h"
#include "input_error.h"

int main(int argc, char** argv) {
  constexpr int kBadInput = 2;
  try {
    rt::CommandLine commandLine;
    if (const auto status = commandLine.parse(argc, argv)) return *status;
    if (commandLine.stabilityChosen()) return rt::runStability(commandLine.stability());
    return rt::runRender(commandLine.render());
  } catch (const rt::InputError& e) {
    for (const std::string& error : e.errors()) std::fprintf(stderr, "rt: %s\n", error.c_str());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt: error: %s\n", e.what());
    return 1;
  }
}
