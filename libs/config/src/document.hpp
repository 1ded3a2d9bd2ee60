// The loaded document: yaml-cpp's tree copied into plain structs that carry
// the usage tracking. Private to the library.
#pragma once

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "chassis/config/config.hpp"

namespace chassis::config::detail {

enum class Kind { null, scalar, sequence, map };

struct Entry;

struct Value {
  Kind kind = Kind::null;
  std::string text;   // scalar text, as written
  bool plain = true;  // unquoted, so it may read as a number or bool; quoted is a string
  int line = 0;       // 1-based; for a mapping or sequence under a key, the key's line
  std::vector<Value> items;
  std::vector<Entry> entries;          // in file order
  std::vector<std::string> queried;  // keys consumers asked for, present or not: typo suggestions
};

struct Entry {
  std::string key;
  int line = 0;
  bool used = false;
  Value value;
};

struct Document {
  Document();
  ~Document();  // hands its rules to collect_rules()' collection when that is on
  Document(const Document&) = delete;
  Document& operator=(const Document&) = delete;

  std::string name;  // the file, as messages name it
  Value root;
  std::vector<Rule> rules;  // what readers asked for (Node::rules), in first-asked order
  std::set<std::pair<std::string, std::string>> rules_seen;
};

}  // namespace chassis::config::detail
