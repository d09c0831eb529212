// dupin: circular arc structures and 3D cyclidic structures for freeform architecture.
#include "cli/cli_common.h"

#include "common/error.h"

#include <algorithm>
#include <iostream>
#include <map>
#include <string>
#include <thread>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace {
/// An error message on one line: embedded line breaks (e.g. from a library) become "; ".
std::string oneLine(std::string message) {
  for (size_t i = message.find('\n'); i != std::string::npos; i = message.find('\n', i))
    message.replace(i, 1, i + 1 < message.size() ? "; " : "");
  return message;
}

int runDupin(int argc, char** argv);
} // namespace

int main(int argc, char** argv) {
  const int code = runDupin(argc, argv);
#if defined(__SANITIZE_ADDRESS__)
  // Sanitizer builds: check for leaks here, once every object of the run is gone but before exit()
  // tears down the worker threads (TBB, Mesa's llvmpipe). LeakSanitizer's at-exit check can race
  // with threads that are exiting and then crash in its own tracer ("Tracer caught signal 11"),
  // which failed a CI run; this check finds the same leaks (it aborts on one) and turns the
  // at-exit check off.
  __lsan_do_leak_check();
#endif
  return code;
}

namespace {
int runDupin(int argc, char** argv) {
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
  app.add_option("--threads", global.threads,
                 "Worker threads of the solvers and level sets (0 = all cores; at most the hardware threads)")
      ->check(CLI::Range(0, 4096));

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
  add(registerPanels);
  add(registerSweep);
  add(registerStrips);
  add(registerExport);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  global.threads = global.threads > 0 ? std::min(global.threads, hardware) : hardware;
  int code = kExitInternal;
  try {
    for (auto& [sub, run] : runners)
      if (sub->parsed()) {
        code = run();
        break;
      }
  } catch (const InputError& e) {
    std::cerr << "dupin: error: " << oneLine(e.what()) << '\n';
    code = kExitBadInput;
  } catch (const OutputError& e) {
    std::cerr << "dupin: error: " << oneLine(e.what()) << '\n';
    code = kExitBadInput;
  } catch (const ComputationError& e) {
    std::cerr << "dupin: failed: " << oneLine(e.what()) << '\n';
    code = kExitNotMet;
  } catch (const std::exception& e) {
    std::cerr << "dupin: internal error: " << oneLine(e.what()) << '\n';
    code = kExitInternal;
  }
  return code;
}
} // namespace
