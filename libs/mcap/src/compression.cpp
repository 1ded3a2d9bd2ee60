// Chunk compression: zstd frames and LZ4 frames (not raw LZ4 blocks), the
// two the MCAP specification lists and every MCAP reader understands.
#include <lz4frame.h>
#include <algorithm>
#include <cstdint>
#include <string>
#include <zstd.h>

#include "codec.hpp"

namespace chassis::mcap {

std::string_view wire_name(Compression c) {
  switch (c) {
    case Compression::None: return "";
    case Compression::Zstd: return "zstd";
    case Compression::Lz4: return "lz4";
  }
  return "";
}

std::string_view to_string(Compression c) { return c == Compression::None ? "none" : wire_name(c); }

std::optional<Compression> parse_compression(std::string_view name) {
  if (name.empty() || name == "none") return Compression::None;
  if (name == "zstd") return Compression::Zstd;
  if (name == "lz4") return Compression::Lz4;
  return std::nullopt;
}

namespace detail {

Compressor::Compressor(Compression c, int level) : c_(c), level_(level) {
  if (c_ == Compression::Zstd) zstd_ = ZSTD_createCCtx();
}

Compressor::~Compressor() {
  if (zstd_ != nullptr) ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
}

std::span<const std::uint8_t> Compressor::compress(std::span<const std::uint8_t> in) {
  switch (c_) {
    case Compression::None: return in;
    case Compression::Zstd: {
      out_.resize(ZSTD_compressBound(in.size()));
      const std::size_t n =
          ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), out_.data(), out_.size(), in.data(), in.size(), level_);
      if (ZSTD_isError(n) != 0) throw std::runtime_error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
      return {out_.data(), n};
    }
    case Compression::Lz4: {
      LZ4F_preferences_t prefs{};
      prefs.compressionLevel = level_;
      prefs.frameInfo.contentSize = in.size();
      out_.resize(LZ4F_compressFrameBound(in.size(), &prefs));
      const std::size_t n = LZ4F_compressFrame(out_.data(), out_.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n) != 0) throw std::runtime_error(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
      return {out_.data(), n};
    }
  }
  return in;
}

void decompress(std::string_view compression, std::span<const std::uint8_t> in, std::uint64_t uncompressed_size,
                std::vector<std::uint8_t>& out, const std::string& file, std::uint64_t offset) {
  const auto at = static_cast<std::int64_t>(offset);
  // A corrupt size field must not make us allocate the machine away.
  if (compression.empty()) {
    if (in.size() != uncompressed_size) {
      throw Error(file, at, "uncompressed chunk holds " + std::to_string(in.size()) + " bytes but says " +
                                std::to_string(uncompressed_size));
    }
    out.assign(in.begin(), in.end());
    return;
  }
  if (uncompressed_size > (std::uint64_t{1} << 32)) {
    throw Error(file, at, "chunk claims " + std::to_string(uncompressed_size) + " uncompressed bytes (over 4 GiB)");
  }
  // The output grows with what the data really decompresses to, never straight
  // to the claimed size: a 100-byte chunk claiming 4 GiB must not allocate 4 GiB
  // before it turns out to hold 10 bytes (found by mcap_fuzz).
  const std::size_t claimed = static_cast<std::size_t>(uncompressed_size);
  const auto grow = [&] {
    if (out.size() == claimed) return false;
    out.resize(std::min(claimed, std::max<std::size_t>(out.size() * 2, 64 * 1024)));
    return true;
  };
  out.clear();
  out.resize(std::min(claimed, std::max<std::size_t>(in.size() * 4, 64 * 1024)));
  if (compression == "zstd") {
    ZSTD_DCtx* dctx = ZSTD_createDCtx();
    if (dctx == nullptr) throw std::runtime_error("zstd: cannot create a decompression context");
    ZSTD_inBuffer src{in.data(), in.size(), 0};
    std::size_t dst_pos = 0;
    std::size_t hint = 1;
    std::string error;
    std::uint8_t probe = 0;
    bool probing = false;  // full at the claimed size: is there more?
    if (in.empty()) hint = 0;  // no frame at all: zero bytes, as ZSTD_decompress says
    while (!in.empty()) {
      ZSTD_outBuffer dst = probing ? ZSTD_outBuffer{&probe, 1, 0} : ZSTD_outBuffer{out.data(), out.size(), dst_pos};
      const std::size_t src_before = src.pos, dst_before = dst.pos;
      hint = ZSTD_decompressStream(dctx, &dst, &src);
      if (ZSTD_isError(hint) != 0) {
        error = std::string("zstd chunk is damaged: ") + ZSTD_getErrorName(hint);
        break;
      }
      if (probing && dst.pos > 0) {
        error = "zstd chunk decompresses to more than " + std::to_string(uncompressed_size) + " bytes";
        break;
      }
      if (!probing) dst_pos = dst.pos;
      if (hint == 0 && src.pos == src.size) break;  // every frame whole
      if (!probing && dst.pos == dst.size) {
        probing = !grow();
        continue;
      }
      if (src.pos == src_before && dst.pos == dst_before) break;  // no progress: the input ends inside a frame
    }
    ZSTD_freeDCtx(dctx);
    if (!error.empty()) throw Error(file, at, error);
    if (hint != 0) throw Error(file, at, "zstd chunk is incomplete: it ends inside a frame");
    if (dst_pos != uncompressed_size) {
      throw Error(file, at, "zstd chunk decompresses to " + std::to_string(dst_pos) + " bytes, not " +
                                std::to_string(uncompressed_size));
    }
    out.resize(dst_pos);
    return;
  }
  if (compression == "lz4") {
    LZ4F_dctx* dctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION)) != 0) {
      throw std::runtime_error("lz4: cannot create a decompression context");
    }
    std::size_t src_pos = 0, dst_pos = 0;
    std::size_t hint = 1;
    while (hint != 0 && src_pos < in.size()) {
      if (dst_pos == out.size()) (void)grow();  // at the claimed size, a call may still end the frame
      std::size_t src_n = in.size() - src_pos;
      std::size_t dst_n = out.size() - dst_pos;
      hint = LZ4F_decompress(dctx, out.data() + dst_pos, &dst_n, in.data() + src_pos, &src_n, nullptr);
      if (LZ4F_isError(hint) != 0) {
        LZ4F_freeDecompressionContext(dctx);
        throw Error(file, at, std::string("lz4 chunk is damaged: ") + LZ4F_getErrorName(hint));
      }
      src_pos += src_n;
      dst_pos += dst_n;
      if (src_n == 0 && dst_n == 0) break;  // no progress: output full or input exhausted
    }
    LZ4F_freeDecompressionContext(dctx);
    if (hint != 0 || dst_pos != uncompressed_size) {
      throw Error(file, at, "lz4 chunk is incomplete: " + std::to_string(dst_pos) + " of " +
                                std::to_string(uncompressed_size) + " bytes decompressed");
    }
    return;
  }
  throw Error(file, at, "chunk uses unknown compression '" + std::string(compression) + "' (known: none, zstd, lz4)");
}

}  // namespace detail
}  // namespace chassis::mcap
