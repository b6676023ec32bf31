// The command line on CLI11: `rt render` bound straight to RenderCommand's option structs (each
// default lives in its struct, each enumerated option is spelled from its enum's name table) and
// `rt stability`.
#pragma once

#include <optional>
#include <vector>

#include <CLI/CLI.hpp>

#include "render_command.h"
#include "stability_command.h"

namespace rt {

class CommandLine {
 public:
  CommandLine();
  CommandLine(const CommandLine&) = delete;  // CLI11 holds pointers into the commands
  CommandLine& operator=(const CommandLine&) = delete;

  // Parses argv into the commands. Returns an exit status when parsing ends the program (--help
  // and --version: 0; a malformed command line: 2, its message printed); nullopt to run the
  // command. Throws InputError for options that parse but do not go together (such as a flag of
  // the backend not chosen).
  std::optional<int> parse(int argc, char** argv);

  bool stabilityChosen() const { return stabilityApp_->parsed(); }
  const RenderCommand& render() const { return render_; }
  const StabilityCommand& stability() const { return stability_; }

 private:
  void addRenderOptions();
  void addFileAccessOptions();
  void addBackendOptions();
  void checkCombinations() const;

  // An option meant for one backend only: given with the other, it is an error.
  struct BackendOption {
    CLI::Option* option;
    Backend backend;
  };

  CLI::App app_;
  CLI::App* renderApp_ = nullptr;
  CLI::App* stabilityApp_ = nullptr;
  RenderCommand render_;
  StabilityCommand stability_;
  std::vector<BackendOption> backendOptions_;
  std::vector<CLI::Option*> imageOptions_;  // options --pixel does not take
  CLI::Option* pixelOption_ = nullptr;
};

}  // namespace rt
