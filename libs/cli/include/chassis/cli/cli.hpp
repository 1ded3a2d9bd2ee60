// The one command-line parser of the stack's programs, on CLI11: every
// service, tool, test helper and benchmark describes its options the same way
// and so gets the same `-h, --help` and the same errors:
//
//   chassis-launch: --exit-with: 1 required NAME missing
//   Run with --help for more information.
//
// and the exit codes of chassis/core/exit_code.hpp (0 after --help, 64 after
// a usage error).
//
//   chassis::cli::App app("chassis-status", "which services are up on every host", "Exit status: ...");
//   app.add_option("--listen", listen_s, "how long to listen")->check(chassis::cli::positive());
//   if (auto code = app.parse_command_line(argc, argv)) return *code;
#pragma once

#include <CLI/CLI.hpp>

#include <algorithm>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace chassis::cli {

class App : public CLI::App {
 public:
  // `program` names the program in errors and the usage line; `summary` is
  // the help's first line; `footer` follows the options (environment, exit
  // status, examples).
  App(std::string program, std::string summary, std::string footer = {});

  // Parses argv. nullopt: go on. Otherwise the code main() returns: 0 after
  // --help (printed on stdout), 64 after a usage error (said on stderr).
  [[nodiscard]] std::optional<int> parse_command_line(int argc, const char* const* argv);
  [[nodiscard]] std::optional<int> parse_command_line(std::vector<std::string> args);

  // A usage error found after parsing (options that exclude each other, a
  // name that is not in the file...), said in the same style; returns 64.
  [[nodiscard]] int usage_error(std::string_view message) const;

  [[nodiscard]] const std::string& program() const { return program_; }

 private:
  std::optional<int> handle(const CLI::ParseError& e) const;
  std::string program_;
};

// Validators whose errors say what was expected and what was given:
//   --tuning: expected both, fuzzy or fixed, got 'slow'
CLI::Validator one_of(std::vector<std::string> choices);
CLI::Validator at_least(double lo);   // a number >= lo
CLI::Validator positive();            // a number > 0
CLI::Validator in_range(double lo, double hi);  // a number in [lo, hi]
CLI::Validator key_value();           // NAME=VALUE with a non-empty NAME

// "a, b or c", for help texts and errors.
std::string join_choices(const std::vector<std::string>& choices);

// NAME=VALUE split at the first '=' (key_value() checked it).
std::pair<std::string, std::string> split_key_value(const std::string& kv);

}  // namespace chassis::cli
