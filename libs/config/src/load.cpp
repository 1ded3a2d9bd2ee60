// Loading: the only place that sees yaml-cpp. Its tree is copied into
// detail::Value so that the public header stays free of it, and so that every
// check that needs the whole mapping (duplicate keys, merge keys) happens once,
// at load time, with the line where the problem is.
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <system_error>

#include "chassis/config/config.hpp"
#include "document.hpp"

namespace chassis::config {
namespace {

using detail::Entry;
using detail::Kind;
using detail::Value;

// Configuration is never this deep; a recursive alias (`a: &x [*x]`, which
// yaml-cpp accepts) is, and would otherwise recurse until the stack ends.
constexpr int kMaxDepth = 64;

// The largest configuration file read; the shipped ones are a few KiB.
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{16} << 20;

int line_of(const YAML::Mark& mark) { return mark.is_null() ? 0 : mark.line + 1; }

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

class Builder {
 public:
  explicit Builder(const std::string& file) : file_(file) {}

  Value build(const YAML::Node& node, const std::string& path, int depth) const {
    Value out;
    out.line = line_of(node.Mark());
    if (depth > kMaxDepth) {
      fail(out.line, path, "nested deeper than " + std::to_string(kMaxDepth) + " levels (a recursive alias?)");
    }
    // yaml-cpp tags plain scalars "?", quoted and block scalars "!".
    const std::string& tag = node.Tag();
    if (!tag.empty() && tag != "?" && tag != "!") {
      fail(out.line, path, "explicit tags such as '" + tag + "' are not supported; quote a value to make it a string");
    }
    switch (node.Type()) {
      case YAML::NodeType::Undefined:
      case YAML::NodeType::Null:
        out.kind = Kind::null;
        break;
      case YAML::NodeType::Scalar:
        out.kind = Kind::scalar;
        out.text = node.Scalar();
        out.plain = tag == "?";
        break;
      case YAML::NodeType::Sequence:
        out.kind = Kind::sequence;
        out.items.reserve(node.size());
        for (std::size_t i = 0; i < node.size(); ++i) {
          out.items.push_back(build(node[i], path + "[" + std::to_string(i) + "]", depth + 1));
        }
        break;
      case YAML::NodeType::Map:
        build_map(node, path, depth, out);
        break;
    }
    return out;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& path, std::string message) const {
    throw Error(file_, line, 0, path, std::move(message));
  }

  void build_map(const YAML::Node& node, const std::string& path, int depth, Value& out) const {
    out.kind = Kind::map;
    std::vector<YAML::Node> merge_sources;
    for (const auto& pair : node) {  // yaml-cpp's iterator yields proxies by value: hold the pair
      const YAML::Node& key = pair.first;
      const int key_line = line_of(key.Mark());
      if (!key.IsScalar()) fail(key_line, path, "a mapping key must be a string, not a sequence, mapping or null");
      const std::string& name = key.Scalar();
      const std::string child_path = join(path, name);

      // YAML merge key: `<<: *defaults` or `<<: [*a, *b]`; a quoted "<<" is an ordinary key.
      if (name == "<<" && key.Tag() == "?") {
        const YAML::Node& source = pair.second;
        if (source.IsMap()) {
          merge_sources.push_back(source);
        } else if (source.IsSequence()) {
          for (const YAML::Node& s : source) {
            if (!s.IsMap()) fail(line_of(s.Mark()), child_path, "a merge key ('<<') takes mappings only");
            merge_sources.push_back(s);
          }
        } else {
          fail(key_line, child_path, "a merge key ('<<') takes a mapping or a sequence of mappings");
        }
        continue;
      }

      for (const Entry& existing : out.entries) {
        if (existing.key == name) {
          fail(key_line, child_path, "duplicate key (first defined on line " + std::to_string(existing.line) + ")");
        }
      }
      Entry entry{name, key_line, false, build(pair.second, child_path, depth + 1)};
      // A block mapping or sequence starts on the line after its key, and an
      // empty value has no position of its own: the key is where a reader looks.
      if (entry.value.kind != Kind::scalar) entry.value.line = key_line;
      out.entries.push_back(std::move(entry));
    }

    // Explicit keys win over merged ones, and an earlier source over a later
    // one (YAML merge key specification).
    for (const YAML::Node& source : merge_sources) {
      Value merged = build(source, path, depth + 1);
      for (Entry& entry : merged.entries) {
        bool present = false;
        for (const Entry& existing : out.entries) present = present || existing.key == entry.key;
        if (!present) out.entries.push_back(std::move(entry));
      }
    }
  }

  const std::string& file_;
};

}  // namespace

Node Node::parse(std::string_view yaml, std::string name) {
  auto doc = std::make_shared<detail::Document>();
  doc->name = std::move(name);

  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(std::string(yaml));
  } catch (const YAML::Exception& e) {
    const bool located = !e.mark.is_null();
    throw Error(doc->name, located ? e.mark.line + 1 : 0, located ? e.mark.column + 1 : 0, "", e.msg);
  }
  if (documents.size() > 1) {
    throw Error(doc->name, line_of(documents[1].Mark()), 0, "",
                "a second YAML document ('---') starts here; a configuration file holds exactly one");
  }
  if (documents.empty() || documents.front().IsNull()) {
    // An empty file is an empty mapping: every required key will be reported missing.
    doc->root.kind = Kind::map;
    doc->root.line = 1;
  } else {
    doc->root = Builder(doc->name).build(documents.front(), "", 0);
  }
  detail::Value* root = &doc->root;
  return Node(std::move(doc), root, "");
}

Node Node::load_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(name, 0, 0, "", "is a directory, not a configuration file");
  }
  // A device or a pipe (`vehicle: /dev/zero`) would never end, or block:
  // only regular files, and of a size configuration has.
  const auto status = std::filesystem::status(path, ec);
  if (!ec && !std::filesystem::is_regular_file(status)) {
    throw Error(name, 0, 0, "", "is not a regular file, so not a configuration file");
  }
  if (!ec && std::filesystem::file_size(path, ec) > kMaxFileBytes && !ec) {
    throw Error(name, 0, 0, "", "is larger than " + std::to_string(kMaxFileBytes >> 20) +
                                    " MiB: not a configuration file");
  }
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) {
    throw Error(name, 0, 0, "", std::string("cannot open the configuration file: ") + std::strerror(errno));
  }
  std::string text;
  char buffer[8192];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) text.append(buffer, n);
  if (std::ferror(file.get())) {
    throw Error(name, 0, 0, "", std::string("cannot read the configuration file: ") + std::strerror(errno));
  }
  return parse(text, name);
}

}  // namespace chassis::config
