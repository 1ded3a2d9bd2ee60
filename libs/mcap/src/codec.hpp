// Little-endian encoding of MCAP's primitive fields (spec: "Serialization").
// Internal to chassis::mcap.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/mcap/mcap.hpp"

namespace chassis::mcap::detail {

class Bytes {
 public:
  std::vector<std::uint8_t> buf;

  void u8(std::uint8_t v) { buf.push_back(v); }
  void u16(std::uint16_t v) { le(v); }
  void u32(std::uint32_t v) { le(v); }
  void u64(std::uint64_t v) { le(v); }
  void raw(std::span<const std::uint8_t> d) { buf.insert(buf.end(), d.begin(), d.end()); }
  void raw(std::string_view s) { buf.insert(buf.end(), s.begin(), s.end()); }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s);
  }
  void map(const KeyValues& m) {
    const std::size_t at = reserve32();
    for (const auto& [k, v] : m) {
      str(k);
      str(v);
    }
    patch32(at);
  }
  // A u32 byte-length prefix filled in later (maps, arrays).
  std::size_t reserve32() {
    const std::size_t at = buf.size();
    u32(0);
    return at;
  }
  void patch32(std::size_t at) {
    const auto n = static_cast<std::uint32_t>(buf.size() - at - 4);
    std::memcpy(buf.data() + at, &n, 4);
  }
  // opcode + u64 length, length patched by end_record().
  std::size_t begin_record(Opcode op) {
    u8(static_cast<std::uint8_t>(op));
    const std::size_t at = buf.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t at) {
    const std::uint64_t n = buf.size() - at - 8;
    std::memcpy(buf.data() + at, &n, 8);
  }
  [[nodiscard]] std::size_t size() const { return buf.size(); }
  void clear() { buf.clear(); }

 private:
  template <class T>
  void le(T v) {
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // the project runs on little-endian hosts only
    buf.insert(buf.end(), b, b + sizeof(T));
  }
};

// Bounds-checked reading of a record's fields; every failure names the file
// offset where the record starts.
class Cursor {
 public:
  Cursor(std::span<const std::uint8_t> data, const std::string& file, std::uint64_t base, std::string_view what)
      : data_(data), file_(file), base_(base), what_(what) {}

  std::uint8_t u8() { return get<std::uint8_t>(); }
  std::uint16_t u16() { return get<std::uint16_t>(); }
  std::uint32_t u32() { return get<std::uint32_t>(); }
  std::uint64_t u64() { return get<std::uint64_t>(); }
  std::string str() {
    const std::uint32_t n = u32();
    need(n);
    std::string s(reinterpret_cast<const char*>(data_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  std::span<const std::uint8_t> bytes(std::uint64_t n) {
    need(n);
    auto s = data_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  KeyValues map() {
    const std::uint32_t n = u32();
    need(n);
    Cursor inner(data_.subspan(pos_, n), file_, base_, what_);
    pos_ += n;
    KeyValues out;
    while (!inner.done()) {
      std::string k = inner.str();
      out[k] = inner.str();
    }
    return out;
  }
  Cursor sub(std::uint32_t n) {
    need(n);
    Cursor c(data_.subspan(pos_, n), file_, base_, what_);
    pos_ += n;
    return c;
  }
  std::span<const std::uint8_t> rest() {
    auto s = data_.subspan(pos_);
    pos_ = data_.size();
    return s;
  }
  [[nodiscard]] bool done() const { return pos_ >= data_.size(); }
  [[noreturn]] void fail(const std::string& why) const {
    throw Error(file_, static_cast<std::int64_t>(base_), std::string(what_) + ": " + why);
  }

 private:
  void need(std::uint64_t n) const {
    if (n > data_.size() - pos_) {
      fail("field runs past the end of the record (" + std::to_string(n) + " bytes wanted, " +
           std::to_string(data_.size() - pos_) + " left)");
    }
  }
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }

  std::span<const std::uint8_t> data_;
  const std::string& file_;
  std::uint64_t base_;
  std::string_view what_;
  std::size_t pos_ = 0;
};

// Chunk compression (src/compression.cpp).
class Compressor {
 public:
  Compressor(Compression c, int level);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  // Returns the compressed bytes (a view into an internal buffer).
  std::span<const std::uint8_t> compress(std::span<const std::uint8_t> in);

 private:
  Compression c_;
  int level_;
  void* zstd_ = nullptr;
  std::vector<std::uint8_t> out_;
};

// Throws Error (at `offset`) for unknown compression and for damaged data.
void decompress(std::string_view compression, std::span<const std::uint8_t> in, std::uint64_t uncompressed_size,
                std::vector<std::uint8_t>& out, const std::string& file, std::uint64_t offset);

}  // namespace chassis::mcap::detail
