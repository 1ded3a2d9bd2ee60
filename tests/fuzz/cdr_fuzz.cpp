// Fuzz target: the CDR deserialiser of every topic type, as a subscriber,
// `logger export` and `logger replay` meet samples from the network or a
// recording. Byte 0 picks the type (its index in msg::kTopicTypes, so a type
// added to idl/ is fuzzed without a change here); the rest is the
// serialized sample, encapsulation header included. A sample that
// deserializes must survive a round trip: serialized again, read back and
// serialized once more, the bytes are the same. Refusal (deserialize returns
// false) is fine; a crash, a sanitizer report or a round trip that changes
// the sample is a finding. Seeds: every type's default sample.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "chassis/dds/dds.hpp"
#include "chassis/msg/types.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace chassis;

template <class T>
void round_trip(std::span<const std::uint8_t> cdr) {
  const msg::TypeId id = msg::TypeTraits<T>::id;
  auto sample = std::make_unique<T>();
  if (!dds::deserialize(id, cdr, sample.get())) return;
  const auto once = dds::serialize(id, sample.get());
  auto again = std::make_unique<T>();
  if (!dds::deserialize(id, once, again.get())) throw std::logic_error("a serialized sample does not deserialize");
  if (dds::serialize(id, again.get()) != once) throw std::logic_error("a round trip changed the sample");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto& type = msg::kTopicTypes[data[0] % msg::kTopicTypes.size()];
  const std::span<const std::uint8_t> cdr(data + 1, size - 1);
  msg::visit_topic_type(type.id, [&]<class T>() { round_trip<T>(cdr); });
  return 0;
}

extern "C" void chassis_fuzz_write_seeds(const char* dir) {
  for (std::size_t i = 0; i < msg::kTopicTypes.size(); ++i) {
    const auto& type = msg::kTopicTypes[i];
    msg::visit_topic_type(type.id, [&]<class T>() {
      auto sample = std::make_unique<T>();
      std::vector<std::uint8_t> bytes{static_cast<std::uint8_t>(i)};
      const auto cdr = dds::serialize(type.id, sample.get());
      bytes.insert(bytes.end(), cdr.begin(), cdr.end());
      std::ofstream(std::string(dir) + "/" + std::string(type.name).substr(type.name.rfind(':') + 1) + ".bin",
                    std::ios::binary)
          .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    });
  }
}
