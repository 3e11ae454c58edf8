// The `mdle` command: one verb per capability (DESIGN.md, "The command line").
#include <cstdio>
#include <iostream>

#include "automata/error.h"
#include "cli/common.h"

namespace mdle::cli {
Action& PendingAction();
}

int main(int argc, char** argv) {
  using namespace mdle::cli;
  CLI::App app{"mdle: the Motion Description Language (MDLe) for nonholonomic robots", "mdle"};
  app.set_version_flag("--version", std::string("mdle ") + MDLE_VERSION);
  app.require_subcommand(1);
  app.footer("Exit codes: 0 done/reached/certified, 1 not reached/violated, 2 bad usage or input, 3 inconclusive.");
  RegisterLanguageCommands(app);
  RegisterExecCommand(app);
  RegisterSenseCommand(app);
  RegisterRunCommand(app);
  RegisterOptimiseCommand(app);
  RegisterCompileCommand(app);
  RegisterVerifyCommands(app);
  RegisterBatchCommand(app);
  // A first word that is neither an option nor a command: say so, with the
  // commands (CLI11 alone would only say that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->check_name(word);
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "mdle: unknown command '" << word << "' (commands: " << names
                << ")\nRun with --help for more information.\n";
      return kBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kBadInput;
  } catch (const mdle::InputError& e) {
    std::cerr << "mdle: " << e.what() << "\n";
    return kBadInput;
  }
  try {
    Action& action = PendingAction();
    if (!action) return kBadInput;
    return action();
  } catch (const mdle::InputError& e) {
    std::cerr << "mdle: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "mdle: out of memory\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "mdle: internal error: " << e.what() << "\n";
    return 70;
  }
}
