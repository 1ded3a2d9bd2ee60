#include "chassis/cli/cli.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "chassis/core/exit_code.hpp"
#include "chassis/core/format.hpp"

namespace chassis::cli {
namespace {

std::string number_text(double v) { return format("%g", v); }

// A number check on the option's text, before CLI11 converts it, so that a
// word and a number out of range get the same message.
CLI::Validator number_check(std::string what, bool (*ok)(double, double), double bound) {
  return CLI::Validator(
      [what, ok, bound](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end == text.c_str() || *end != '\0' || !std::isfinite(v) || !ok(v, bound)) {
          return "expected " + what + ", got '" + text + "'";
        }
        return {};
      },
      what, "number");
}

}  // namespace

App::App(std::string program, std::string summary, std::string footer)
    : CLI::App(std::move(summary), program), program_(std::move(program)) {
  set_help_flag("-h,--help", "print this help and exit");
  if (!footer.empty()) this->footer(std::move(footer));
  get_formatter()->column_width(32);
  // Every option of a stack program is written out (no prefix matching, no
  // /windows style): what a script passes today means the same tomorrow.
  allow_windows_style_options(false);
}

std::optional<int> App::handle(const CLI::ParseError& e) const {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {  // --help
    std::cout << help() << std::flush;
    return exit_code::kOk;
  }
  return usage_error(e.what());
}

std::optional<int> App::parse_command_line(int argc, const char* const* argv) {
  try {
    parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return handle(e);
  }
  return std::nullopt;
}

std::optional<int> App::parse_command_line(std::vector<std::string> args) {
  // CLI11 takes a vector in reverse order (it pops from the back).
  std::reverse(args.begin(), args.end());
  try {
    parse(args);
  } catch (const CLI::ParseError& e) {
    return handle(e);
  }
  return std::nullopt;
}

int App::usage_error(std::string_view message) const {
  std::fflush(stdout);
  std::cerr << program_ << ": " << message << "\nRun with --help for more information.\n" << std::flush;
  return exit_code::kUsage;
}

std::string join_choices(const std::vector<std::string>& choices) {
  std::string s;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (i > 0) s += i + 1 == choices.size() ? " or " : ", ";
    s += choices[i];
  }
  return s;
}

CLI::Validator one_of(std::vector<std::string> choices) {
  const std::string all = join_choices(choices);
  return CLI::Validator(
      [choices = std::move(choices), all](std::string& text) -> std::string {
        for (const auto& c : choices) {
          if (c == text) return {};
        }
        return "expected " + all + ", got '" + text + "'";
      },
      all, "one of");
}

CLI::Validator at_least(double lo) {
  return number_check("a number >= " + number_text(lo), [](double v, double b) { return v >= b; }, lo);
}

CLI::Validator positive() {
  return number_check("a number > 0", [](double v, double b) { return v > b; }, 0.0);
}

CLI::Validator in_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end == text.c_str() || *end != '\0' || !(v >= lo && v <= hi)) {
          return "expected a number in " + number_text(lo) + ".." + number_text(hi) + ", got '" + text + "'";
        }
        return {};
      },
      number_text(lo) + ".." + number_text(hi), "range");
}

CLI::Validator key_value() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const auto eq = text.find('=');
        if (eq == std::string::npos || eq == 0) return "expected NAME=VALUE, got '" + text + "'";
        return {};
      },
      "NAME=VALUE", "key_value");
}

std::pair<std::string, std::string> split_key_value(const std::string& kv) {
  const auto eq = kv.find('=');
  return {kv.substr(0, eq), eq == std::string::npos ? std::string{} : kv.substr(eq + 1)};
}

}  // namespace chassis::cli
