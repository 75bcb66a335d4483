// mlrobot: a thin command line over the mixedloop library.
//
//   mlrobot run CONFIG [-o DIR]   run every step and write the step tables
//   mlrobot check CONFIG          validate, print the topology and the mobility
//
// Exit codes: 0 success; 2 usage; 3 invalid input (file, schema, topology, mobility);
// 4 numerical failure (dead point, no convergence); 1 internal error.
// Diagnostics on stderr as "mlrobot: error: FILE: what".

#include <mixedloop/io.hpp>
#include <mixedloop/mixedloop.hpp>

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>
#include <new>
#include <string>

namespace {
enum ExitCode { Success = 0, Internal = 1, Usage = 2, InvalidInput = 3, Numerical = 4 };
}

int main(int argc, char** argv)
{
  CLI::App app{"mlrobot: kinematic analysis of serial robots with closed loops (mixed-loop robots)",
               "mlrobot"};
  app.set_version_flag("--version", std::string("mlrobot ") + MIXEDLOOP_VERSION_STRING);
  app.require_subcommand(1);

  std::string config_path;
  std::string output_dir;
  CLI::App* run = app.add_subcommand("run", "Run every step and write the step tables (CSV)");
  run->add_option("CONFIG", config_path, "Run configuration (JSON, \"mlrobot\": 1)")->required();
  run->add_option("-o,--output", output_dir,
                  "Output directory (default: output.directory of the configuration)");
  CLI::App* check = app.add_subcommand("check", "Validate a configuration and print its topology");
  check->add_option("CONFIG", config_path, "Run configuration (JSON, \"mlrobot\": 1)")->required();

  try {
    app.parse(argc, argv);
    const mixedloop::RunConfig config = mixedloop::loadRunConfig(config_path);
    if (check->parsed()) {
      std::cout << mixedloop::describeTopology(config);
      std::string why;
      if (!mixedloop::checkStartMobility(config, &why)) throw mixedloop::InputError(config.path + ": " + why);
      return Success;
    }
    const std::string dir = output_dir.empty() ? config.output_directory : output_dir;
    const mixedloop::RunOutcome outcome = mixedloop::runAnalysis(config, dir);
    if (!outcome.ok()) {
      std::cerr << "mlrobot: error: " << config.path << ": " << outcome.message << "\n";
      return Numerical;
    }
    std::cout << "mlrobot: " << outcome.steps_completed << " steps written to " << dir << "\n";
    return Success;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "mlrobot: error: " << e.what() << "\nRun 'mlrobot --help' for usage.\n";
    return Usage;
  } catch (const mixedloop::InputError& e) {
    std::cerr << "mlrobot: error: " << e.what() << "\n";
    return InvalidInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "mlrobot: error: out of memory\n";
    return Internal;
  } catch (const std::exception& e) {
    std::cerr << "mlrobot: error: internal error: " << e.what() << "\n";
    return Internal;
  }
}
