// dupin: circular arc structures and 3D cyclidic structures for freeform architecture.
#include "cli/cli_common.h"

#include "common/error.h"

#include <iostream>
#include <map>

int main(int argc, char** argv) {
  using namespace dupin;
  using namespace dupin::cli;
  CLI::App app{"dupin - circular arc structures and 3D cyclidic structures for freeform architecture.\n"
               "Run 'dupin COMMAND --help' for the options of a command."};
  app.require_subcommand(1);
  app.fallthrough(); // --quiet and --verbose also after the command name
  app.set_version_flag("--version", "dupin 0.1.0");
  GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "Print nothing but errors");
  app.add_flag("-v,--verbose", global.verbose, "Print debugging detail");

  std::map<CLI::App*, CommandRunner> runners;
  auto add = [&](CommandRunner (*reg)(CLI::App&, const GlobalOptions&)) {
    const size_t before = app.get_subcommands({}).size();
    CommandRunner run = reg(app, global);
    runners[app.get_subcommands({})[before]] = std::move(run);
  };
  add(registerShell);
  add(registerGenerate);
  add(registerCas);
  add(registerInfo);
  add(registerVolume);
  add(registerDof);
  add(registerRender);
  add(registerNetwork);
  add(registerCircularize);
  add(registerSurface);
  add(registerFit);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  try {
    for (auto& [sub, run] : runners)
      if (sub->parsed()) return run();
  } catch (const InputError& e) {
    std::cerr << "dupin: error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const OutputError& e) {
    std::cerr << "dupin: error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const ComputationError& e) {
    std::cerr << "dupin: failed: " << e.what() << '\n';
    return kExitNotMet;
  } catch (const std::exception& e) {
    std::cerr << "dupin: internal error: " << e.what() << '\n';
    return kExitInternal;
  }
  return kExitInternal;
}
