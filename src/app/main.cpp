// rt: the command line (src/app/command_line.cpp).
#include "run_command_line.h"

int main(int argc, char** argv) { return rt::runCommandLine(argc, argv); }
