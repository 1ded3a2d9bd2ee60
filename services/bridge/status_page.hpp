// The status page the bridge serves over plain HTTP on its own port, for a
// phone or tablet beside the vehicle: GET / is a self-contained page that
// reads GET /status.json once a second and shows which services are up on
// which host, the e-stop and who raised it, the RT loops' statistics, the
// latest diagnostics and the bridge's own clients and drops. The judging is
// chassis-status's own (tools/status), so the page and the command agree.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "bridge.hpp"
#include "listener.hpp"
#include "ws_server.hpp"

namespace chassis::bridge {

struct PageContext {
  std::string bridge_name;  // "bridge@local"
  std::string replay_file;  // "" live
  std::int64_t now_ns = 0;  // the bridge's clock (the recording's during a replay)
  std::size_t diagnostics = 20;  // newest shown
};

// The JSON document of GET /status.json.
std::string status_json(const status::Listener& heard, const status::Settings& settings, const Report& bridge,
                        const PageContext& context);

// GET /, /status.json, /layout.json (the shipped Foxglove layout); 404 otherwise.
ws::HttpReply serve(std::string_view path, const std::function<std::string()>& status);

// The page itself and the layout, compiled in (status_page.html,
// deploy/foxglove/chassis_layout.json).
extern const char* const kStatusPageHtml;
extern const char* const kFoxgloveLayoutJson;

}  // namespace chassis::bridge
