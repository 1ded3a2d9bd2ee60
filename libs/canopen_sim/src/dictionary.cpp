#include "dictionary.hpp"


namespace chassis::canopen_sim {

namespace abort_code = canopen::abort_code;
using canopen::ObjectAddress;

Dictionary::Entry& Dictionary::add(ObjectAddress a, std::size_t size, bool writable, std::uint64_t initial) {
  Entry& e = entries_[a];
  e.size = size;
  e.writable = writable;
  e.value = e.initial = initial;
  return e;
}

Dictionary::Entry* Dictionary::find(ObjectAddress a) {
  auto it = entries_.find(a);
  return it == entries_.end() ? nullptr : &it->second;
}

std::uint64_t Dictionary::value(ObjectAddress a) {
  Entry* e = find(a);
  if (e == nullptr) return 0;
  return e->get ? e->get() : e->value;
}

void Dictionary::reset(std::uint16_t lo, std::uint16_t hi) {
  for (auto& [a, e] : entries_) {
    if (a.index >= lo && a.index <= hi) e.value = e.initial;
  }
}

std::uint32_t Dictionary::read(ObjectAddress a, std::vector<std::uint8_t>& out) {
  Entry* e = find(a);
  if (e == nullptr) return missing(a);
  if (!e->readable) return abort_code::kWriteOnly;
  if (e->size == 0) {
    out.assign(e->text.begin(), e->text.end());
  } else {
    out = canopen::le_bytes(e->get ? e->get() : e->value, e->size);
  }
  return 0;
}

std::uint32_t Dictionary::write(ObjectAddress a, std::span<const std::uint8_t> data) {
  if (auto it = refused_.find(a); it != refused_.end()) return it->second;
  Entry* e = find(a);
  if (e == nullptr) return missing(a);
  if (!e->writable) return abort_code::kReadOnly;
  if (e->size == 0) {
    if (data.size() > 64) return abort_code::kLengthTooHigh;
    e->text.assign(data.begin(), data.end());
    return 0;
  }
  if (data.size() < e->size) return abort_code::kLengthTooLow;
  if (data.size() > e->size) return abort_code::kLengthTooHigh;
  const std::uint64_t v = canopen::from_le(data);
  if (e->on_write) {
    if (const std::uint32_t code = e->on_write(v); code != 0) return code;
  }
  e->value = v;
  return 0;
}

std::uint32_t Dictionary::missing(ObjectAddress a) const {
  for (const auto& [k, e] : entries_) {
    if (k.index == a.index) return abort_code::kNoSubindex;
  }
  return abort_code::kNoObject;
}

}  // namespace chassis::canopen_sim
