// Fuzz target: everything the Foxglove bridge (services/bridge) parses from a
// WebSocket client — JSON operations, binary client-publish frames and the
// OperatorInput they carry, as CDR or JSON. The first byte picks the path:
//   0 a text frame (subscribe, unsubscribe, advertise, ...), then each
//     advertised channel through the client-publish check;
//   1 a binary frame, its payload decoded as CDR;
//   2 a binary frame, its payload decoded as JSON;
//   3 the rest decoded as JSON OperatorInput directly.
// A malformed input must end in protocol::Error (what the bridge sends back
// as an error status); any other exception, crash, hang or leak is a finding.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>

#include "protocol.hpp"
#include "publish.hpp"

namespace pr = chassis::bridge::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::span<const std::uint8_t> rest(data + 1, size - 1);
  const std::string_view text(reinterpret_cast<const char*>(rest.data()), rest.size());
  try {
    switch (data[0] % 4) {
      case 0: {
        const auto op = pr::parse_client_text(text);
        if (const auto* a = std::get_if<pr::Advertise>(&op)) {
          for (const auto& c : a->channels) (void)chassis::bridge::refuse_client_channel(c, true);
        }
        break;
      }
      case 1:
      case 2: {
        const auto d = pr::parse_client_binary(rest);
        (void)chassis::bridge::decode_operator_input(data[0] % 4 == 1 ? "cdr" : "json", d.payload);
        break;
      }
      default: (void)chassis::bridge::decode_operator_input("json", rest); break;
    }
  } catch (const pr::Error&) {
    // refused with a reason: what the bridge answers with
  }
  return 0;
}
