// Rows x columns rule tables (engine.hpp, RuleTable) expanded into rules.
#include <stdexcept>
#include <string>

#include "chassis/fuzzy/engine.hpp"

namespace chassis::fuzzy {

std::vector<Rule> expand(const RuleTable& table) {
  for (const auto& out : table.outputs) {
    if (out.cells.size() != table.row_terms.size()) {
      throw std::invalid_argument("rule table for '" + out.output + "': " + std::to_string(out.cells.size()) +
                                  " rows, expected one per row term (" +
                                  std::to_string(table.row_terms.size()) + ")");
    }
    for (std::size_t r = 0; r < out.cells.size(); ++r) {
      if (out.cells[r].size() != table.column_terms.size()) {
        throw std::invalid_argument("rule table for '" + out.output + "', row '" + table.row_terms[r] +
                                    "': " + std::to_string(out.cells[r].size()) +
                                    " cells, expected one per column term (" +
                                    std::to_string(table.column_terms.size()) + ")");
      }
    }
  }
  std::vector<Rule> rules;
  for (std::size_t r = 0; r < table.row_terms.size(); ++r) {
    for (std::size_t c = 0; c < table.column_terms.size(); ++c) {
      Rule rule;
      rule.antecedents = {{table.row_input, table.row_terms[r], false}, {table.column_input, table.column_terms[c], false}};
      rule.weight = table.weight;
      for (const auto& out : table.outputs) {
        if (!out.cells[r][c].empty()) rule.consequents.push_back({out.output, out.cells[r][c]});
      }
      if (!rule.consequents.empty()) rules.push_back(std::move(rule));
    }
  }
  return rules;
}

}  // namespace chassis::fuzzy
