// rt's whole command line in one call, declared apart from command_line.h so that main.cpp does
// not compile CLI11 a second time.
#pragma once

namespace rt {

// Parses argv and runs the command it names (rt render, rt stability, --help, --version).
// Returns the exit status: 0 on success, 2 on bad input (each error on its own "rt: " line of
// stderr), 3 when --compare finds a pixel over its tolerance, 1 on any other failure.
int runCommandLine(int argc, char** argv);

}  // namespace rt
