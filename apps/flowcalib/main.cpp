// flowcalib: the command line (CLI11). Exit codes: 0 done; 1 an error in the input or the
// work, as one line on stderr; 2 a usage error (unknown command or option, a missing
// argument), with a pointer to --help.
#include <malloc.h>

#include <csignal>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>

#include "commands.hpp"
#include "flowcalib/config/config.hpp"
#include "flowcalib/runner/build_info.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace {

constexpr const char* kFooter =
    "Plugins are searched in the build's and the install's plugin folder, FLOWCALIB_PLUGIN_PATH (':'-separated) and the "
    "experiment's plugin_paths.\nExit codes: 0 done, 1 an error (one line on stderr), 2 a usage error.\n"
    "`flowcalib COMMAND --help` lists a command's options.";

// `text` on one line with its bytes readable: control bytes and bytes that are not UTF-8 (a
// binary file read as text, say) as \xNN.
std::string printable(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t length = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool valid = length > 0 && i + length <= text.size() && (length > 1 || (c >= 0x20 && c != 0x7F));
    for (std::size_t k = 1; valid && k < length; ++k) valid = (static_cast<unsigned char>(text[i + k]) >> 6) == 0x2;
    if (valid) {
      out.append(text, i, length);
      i += length;
      continue;
    }
    char escaped[8];
    std::snprintf(escaped, sizeof escaped, "\\x%02X", c);
    out += escaped;
    ++i;
  }
  return out;
}

// CLI11's message, except for a misspelt command, which it reports as a missing one, and an
// unknown option before any command, which it reports as no command.
std::string usage_problem(const CLI::App& app, const std::vector<std::string>& argv, const CLI::ParseError& e) {
  const auto word = std::find_if(argv.begin() + 1, argv.end(), [](const std::string& a) { return !a.starts_with("-"); });
  for (auto a = argv.begin() + 1; a != word; ++a)
    if (const auto name = a->substr(0, a->find('=')); !app.get_option_no_throw(name) && name != "-h" && name != "--help")
      return "unknown option '" + printable(name) + "' (before a command: -q, -v, --version, --help)";
  std::vector<std::string> commands;
  for (const auto* c : app.get_subcommands([](const CLI::App*) { return true; })) commands.push_back(c->get_name());
  if (word == argv.end() || std::find(commands.begin(), commands.end(), *word) != commands.end()) return e.what();
  return "unknown command '" + *word + "'; did you mean '" + flowcalib::closest_match(*word, commands) + "'? (" +
         flowcalib::join(commands) + ")";
}

// `flowcalib help [COMMAND]`: `flowcalib [COMMAND] --help`.
int help_command(const CLI::App& app, const std::vector<std::string>& argv) {
  if (argv.size() < 3) {
    std::cout << app.help();
    return 0;
  }
  for (const auto* c : app.get_subcommands([](const CLI::App*) { return true; }))
    if (c->get_name() == argv[2]) {
      std::cout << c->help(app.get_name());
      return 0;
    }
  std::cerr << "flowcalib: usage error: no command '" << printable(argv[2]) << "' (flowcalib --help lists them)\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // Per-sample clouds and KD-trees are a few MB each: keep them on the heap rather than
  // mapping and unmapping fresh pages for every one (that cost a third of the run in sys).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  // Past a file size limit (ulimit -f) a write then fails, and is reported and cleaned up,
  // instead of the signal ending the process with a half-written temporary file.
  std::signal(SIGXFSZ, SIG_IGN);
  flowcalib::cli::Globals g;
  g.argv.assign(argv, argv + argc);
  CLI::App app{"FlowCalib: finds a LiDAR's rotational miscalibration from the scene flow of static points.", "flowcalib"};
  app.footer(kFooter);
  app.set_version_flag("--version", "flowcalib " + flowcalib::build_info().describe());
  app.add_flag("-q,--quiet", g.quiet, "print only results, warnings and errors");
  app.add_flag("-v,--verbose", g.verbose, "also print what each step loaded and skipped");
  app.fallthrough();  // -q and -v after the command too
  app.require_subcommand(1);
  flowcalib::cli::add_run_commands(app, g);
  flowcalib::cli::add_slurm_command(app, g);
  flowcalib::cli::add_detect_command(app, g);
  flowcalib::cli::add_data_commands(app, g);
  flowcalib::cli::add_plot_command(app, g);
  flowcalib::cli::add_flow_command(app, g);
  flowcalib::cli::add_picture_command(app, g);
  flowcalib::cli::add_bench_command(app, g);
  flowcalib::cli::add_info_commands(app, g);
  flowcalib::cli::add_schema_command(app, g);
  flowcalib::cli::add_docs_commands(app, g);
  try {
    if (argc >= 2 && std::string(argv[1]) == "help") return help_command(app, g.argv);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (argc == 1) {
      std::cout << app.help();
      return 2;
    }
    std::cerr << "flowcalib: usage error: " << usage_problem(app, g.argv, e) << " (flowcalib --help, flowcalib COMMAND --help)\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "flowcalib: error: out of memory\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "flowcalib: error: " << printable(e.path1().string()) << (e.path2().empty() ? "" : " -> " + printable(e.path2().string()))
              << ": " << e.code().message() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "flowcalib: error: " << printable(e.what()) << "\n";
    return 1;
  }
  return g.exit_code;
}
