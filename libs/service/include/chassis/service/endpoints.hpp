// Which topics each program of the stack writes and which it reads, beside
// the topic table (topics.hpp). DDS Security's permissions are derived from
// it (tools/security): a program may publish exactly what it writes here and
// subscribe to exactly what it reads. tests/integration/endpoint_table_test
// runs the stack and checks every endpoint seen through discovery against
// it, so the table cannot drift from the code.
//
// A program that writes or reads a topic not listed here fails to create
// that endpoint under security: add the topic to its row (and provision the
// keystore again) when a service gains one.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace chassis::endpoints {

// One program's endpoints. Topic names may hold DDS Security's wildcards
// (`*`, `?`), as permissions documents do.
struct Row {
  std::string_view role{};  // "planner", "recorder", ... (role_of)
  std::vector<std::string_view> writes{};
  std::vector<std::string_view> reads{};
  // The recorder reads whatever is on the domain; the replayer writes what
  // its configuration says it stands in for (tools/security reads it), on
  // top of the topics above.
  bool reads_everything = false;
  bool writes_recorded_topics = false;
  // Topics it writes only when a boolean key of its configuration file is
  // true (the bridge's client_publish): granted from the service's
  // configuration when the keystore is provisioned.
  struct IfConfigured {
    std::string_view key{};
    std::vector<std::string_view> writes{};
  };
  std::vector<IfConfigured> writes_if_configured{};
};

// Every row: the services, the logger's two roles, and the tools that join
// the domain (chassis-launch, chassis-status).
std::span<const Row> table();
// The row of `role`, or nullptr.
const Row* find(std::string_view role);

// The role of a program started as `executable` (a path or a name) with
// `command` (the logger's subcommand): "logger" + "record" is the recorder,
// "logger" + "replay" the replayer, chassis-launch the launcher,
// chassis-status the status tool, any other its executable's name. Empty
// when that is no role of the table.
std::string role_of(std::string_view executable, std::span<const std::string> command = {});

// Whether `topic` is among `patterns` (`*` matches any run of characters,
// `/` included; `?` one character), as the vendors match permissions.
bool matches(std::span<const std::string_view> patterns, std::string_view topic);

}  // namespace chassis::endpoints
