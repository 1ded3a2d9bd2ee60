// A simulated drive's object dictionary: the entries the SDO server reads and
// writes, each a stored value or a live one (statusword, actual velocity),
// with a check-and-apply hook for writes (the PDO mapping rules live in
// those hooks, virtual_drive_objects.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "chassis/canopen/sdo.hpp"

namespace chassis::canopen_sim {

class Dictionary final : public canopen::ObjectDictionary {
 public:
  struct Entry {
    std::size_t size = 0;  // bytes; 0 = visible string
    bool readable = true;
    bool writable = false;
    std::uint64_t value = 0;
    std::uint64_t initial = 0;
    std::string text;
    std::function<std::uint64_t()> get;                     // live value (statusword, actual velocity)
    std::function<std::uint32_t(std::uint64_t)> on_write;  // validates and applies; abort code or 0
  };

  Entry& add(canopen::ObjectAddress a, std::size_t size, bool writable, std::uint64_t initial = 0);
  Entry* find(canopen::ObjectAddress a);
  std::uint64_t value(canopen::ObjectAddress a);
  // Resets the objects in [lo, hi] to their power-on values.
  void reset(std::uint16_t lo, std::uint16_t hi);
  // SDO writes to `a` are refused with `abort_code` (fault injection).
  void refuse_write(canopen::ObjectAddress a, std::uint32_t abort_code) { refused_[a] = abort_code; }

  std::uint32_t read(canopen::ObjectAddress a, std::vector<std::uint8_t>& out) override;
  std::uint32_t write(canopen::ObjectAddress a, std::span<const std::uint8_t> data) override;

 private:
  [[nodiscard]] std::uint32_t missing(canopen::ObjectAddress a) const;

  std::map<canopen::ObjectAddress, Entry> entries_;
  std::map<canopen::ObjectAddress, std::uint32_t> refused_;
};

}  // namespace chassis::canopen_sim
