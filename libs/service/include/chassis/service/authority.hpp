// Who may release what (docs/safety.md, "Who may release a stop"). Anyone may
// stop the vehicle; only the deployment's operator consoles may drive it and
// release what stopped it — an e-stop, a latched stop, a drive fault.
//
// The consoles are named by the deployment (`operators:`, by default its
// teleop services) and reach every process as CHASSIS_OPERATORS. A sample's
// writer is judged by the authenticated identity DDS Security gives it when
// security is on (dds::SampleInfo::writer_identity), else by the source id in
// its header — which any participant can claim, so without security this
// guards against mistakes (a second console, a test tool, a bridge nobody
// named), not against a participant that lies. Under security a sample
// without an authenticated identity (a GUID prefix that is no peer of the
// deployment's keystore) is refused: header.source is never trusted then.
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/dds/dds.hpp"
#include "chassis/msg/types.hpp"

namespace chassis::service {

class Operators {
 public:
  // Entries are "<service>@<host>" or a bare "<service>" (at any host).
  // `secured`: the participant that hears the samples runs DDS Security
  // (dds::Participant::secure()), so every sample must carry its writer's
  // authenticated identity.
  explicit Operators(std::vector<std::string> entries, bool secured = false);
  // CHASSIS_OPERATORS, comma-separated entries; unset or empty: "teleop".
  // `secured` as above: pass the listening participant's secure().
  // Throws std::invalid_argument for an entry that is not a name.
  static Operators from_environment(bool secured);

  // Whether the sample's writer is an operator. With an authenticated
  // identity on the sample it must be an operator's and equal header.source;
  // without one: refused when secured, else header.source must be an
  // operator's. `why` (if given) says why not.
  [[nodiscard]] bool admits(const msg::MessageHeader& header, const dds::SampleInfo& info,
                            std::string* why = nullptr) const;
  [[nodiscard]] bool names(std::string_view source) const;
  [[nodiscard]] const std::vector<std::string>& entries() const { return entries_; }
  [[nodiscard]] std::string describe() const;  // "teleop, bridge@tablet"
  [[nodiscard]] bool secured() const { return secured_; }

 private:
  std::vector<std::string> entries_;
  bool secured_ = false;
};

// The authenticated identity of a sample's writer, "" when DDS gives none
// (security off, or a vendor that does not tell).
std::string writer_identity(const dds::SampleInfo& info);

// The operator's reset button: rising edges of OperatorInput.reset per
// writer (a held button is one reset), from operators only. Thread-safe.
class ResetButton {
 public:
  explicit ResetButton(Operators operators) : operators_(std::move(operators)) {}
  enum class Edge { None, Reset, Refused };
  // Refused: a rising edge from a writer that is no operator; `why` says who.
  Edge on_input(const msg::OperatorInput& in, const dds::SampleInfo& info, std::string* why = nullptr);
  [[nodiscard]] const Operators& operators() const { return operators_; }

 private:
  Operators operators_;
  std::mutex mutex_;
  std::map<std::string, bool> held_;  // by writer: its authenticated identity, else header.source
};

}  // namespace chassis::service
