// `flowcalib man` and `flowcalib completion`: the manual page and the bash completion, written
// from the command line's own tree of commands and options, so that neither drifts from
// `--help`. The build writes both and the install puts them in share/man/man1 and
// share/bash-completion/completions.
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

#include "commands.hpp"
#include "flowcalib/runner/build_info.hpp"

namespace flowcalib::cli {
namespace {

// Every command below `app` (not `help`'s alias), depth first, with its path of names.
void walk(const CLI::App& app, const std::string& path, std::vector<std::pair<std::string, const CLI::App*>>& out) {
  out.emplace_back(path, &app);
  for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    walk(*sub, path + " " + sub->get_name(), out);
}

std::vector<std::string> option_names(const CLI::Option& o) {
  std::vector<std::string> names;
  for (const auto& s : o.get_snames()) names.push_back("-" + s);
  for (const auto& l : o.get_lnames()) names.push_back("--" + l);
  return names;
}

// Words for roff: backslashes and hyphens escaped.
std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '\\' ? std::string("\\e") : c == '-' ? std::string("\\-") : std::string(1, c);
  return out;
}

// A paragraph for roff: escaped, each line ended, none starting with a control character.
std::string roff(const std::string& text) {
  std::string safe;
  std::istringstream lines(escape(text));
  for (std::string line; std::getline(lines, line);) safe += (line.starts_with('.') || line.starts_with('\'') ? "\\&" : "") + line + "\n";
  return safe;
}

void write_man(const CLI::App& app) {
  const auto& info = build_info();
  std::cout << ".TH FLOWCALIB 1 \"\" \"flowcalib " << info.version << "\" \"User Commands\"\n.SH NAME\nflowcalib \\- "
            << roff(app.get_description()) << ".SH SYNOPSIS\n.B flowcalib\n[\\fB\\-q\\fR|\\fB\\-v\\fR] \\fICOMMAND\\fR [\\fIOPTIONS\\fR]\n"
            << ".SH DESCRIPTION\nEach command's options follow; \\fBflowcalib COMMAND \\-\\-help\\fR prints the same. The README and "
               "docs/ of the sources explain the method, the experiment file and the plugins.\n.SH COMMANDS\n";
  std::vector<std::pair<std::string, const CLI::App*>> commands;
  walk(app, "flowcalib", commands);
  for (const auto& [path, command] : commands) {
    std::cout << ".SS \"" << escape(path) << "\"\n" << roff(command->get_description());
    for (const auto* o : command->get_options()) {
      std::string label;
      for (const auto& n : option_names(*o)) label += (label.empty() ? "" : ", ") + std::string("\\fB") + escape(n) + "\\fR";
      if (label.empty()) label = "\\fI" + escape(o->get_name(true)) + "\\fR";
      if (!o->get_type_name().empty()) label += " " + escape(o->get_type_name());
      std::cout << ".TP\n" << label << "\n" << roff(o->get_description().empty() ? " " : o->get_description());
    }
  }
  std::cout << ".SH EXIT STATUS\n0 done, 1 an error (one line on standard error), 2 a usage error; \\fBdetect \\-\\-fail\\-on\\fR adds 3 "
               "(a drive misaligned) and 4 (a drive not aligned).\n.SH ENVIRONMENT\n.TP\n.B FLOWCALIB_PLUGIN_PATH\n"
               "folders of plugins, ':'\\-separated, searched after the installed plugin folder.\n";
}

void write_completion(const CLI::App& app) {
  static const std::regex plain("[A-Za-z0-9_.-]+");
  std::vector<std::pair<std::string, const CLI::App*>> commands;
  walk(app, "flowcalib", commands);
  std::cout << "# bash completion of flowcalib, written by `flowcalib completion` (flowcalib " << build_info().version
            << ")\n_flowcalib() {\n  local cur=${COMP_WORDS[COMP_CWORD]} path=flowcalib i\n  local -A commands options\n";
  for (const auto& [path, command] : commands) {
    std::string subs, opts;
    for (const auto* sub : command->get_subcommands([](const CLI::App*) { return true; }))
      if (std::regex_match(sub->get_name(), plain)) subs += (subs.empty() ? "" : " ") + sub->get_name();
    for (const auto* o : command->get_options())
      for (const auto& n : option_names(*o))
        if (std::regex_match(n, plain)) opts += (opts.empty() ? "" : " ") + n;
    std::cout << "  commands['" << path << "']='" << subs << "' options['" << path << "']='" << opts << "'\n";
  }
  std::cout << "  for ((i = 1; i < COMP_CWORD; i++)); do\n"
               "    [[ -n ${commands[\"$path ${COMP_WORDS[i]}\"]+set} ]] && path=\"$path ${COMP_WORDS[i]}\"\n"
               "  done\n"
               "  if [[ $cur == -* ]]; then\n"
               "    mapfile -t COMPREPLY < <(compgen -W \"${options[$path]}\" -- \"$cur\")\n"
               "  else\n"
               "    mapfile -t COMPREPLY < <(compgen -W \"${commands[$path]}\" -- \"$cur\")\n"
               "    ((${#COMPREPLY[@]})) || mapfile -t COMPREPLY < <(compgen -f -- \"$cur\")\n"
               "  fi\n"
               "}\n"
               "complete -o filenames -F _flowcalib flowcalib\n";
}

}  // namespace

void add_docs_commands(CLI::App& app, Globals& /*g*/) {
  app.add_subcommand("man", "the manual page (roff) of every command and option, as --help gives them")->callback([&app] { write_man(app); });
  app.add_subcommand("completion", "a bash completion script of the commands and options: source it, or install it in "
                                   "share/bash-completion/completions/flowcalib")
      ->callback([&app] { write_completion(app); });
}

}  // namespace flowcalib::cli
