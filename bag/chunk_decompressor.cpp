#include "bag/chunk_decompressor.h"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>

namespace hslam::bag {
namespace {

// The output starts at most this large and doubles as the data fills it, so memory follows
// the bytes really produced, not the size a (possibly corrupt) chunk header claims.
constexpr std::size_t kInitialOutputBytes = std::size_t(1) << 20;

void StartOutput(std::uint64_t expected_size, std::size_t input_size,
                 std::vector<std::uint8_t>* out) {
  const std::uint64_t guess = std::max<std::uint64_t>(kInitialOutputBytes, 4 * input_size);
  out->resize(static_cast<std::size_t>(std::min(expected_size, guess)));
}

// Makes room for more output; false when the output already holds expected_size bytes.
bool Grow(std::uint64_t expected_size, std::vector<std::uint8_t>* out) {
  if (out->size() >= expected_size) return false;
  out->resize(static_cast<std::size_t>(std::min<std::uint64_t>(expected_size, 2 * out->size())));
  return true;
}

// The chunk's bytes must give exactly the size its header names.
bool Finish(const char* codec, std::uint64_t produced, std::uint64_t expected_size, bool input_left,
            std::string* why) {
  if (produced == expected_size && !input_left) return true;
  *why = std::string(codec) + " chunk decompresses to " + std::to_string(produced) +
         (input_left ? " bytes or more" : " bytes") + ", its header says " +
         std::to_string(expected_size);
  return false;
}

}  // namespace

struct ChunkDecompressor::Contexts {
  LZ4F_dctx* lz4 = nullptr;
  ZSTD_DCtx* zstd = nullptr;
  ~Contexts() {
    if (lz4 != nullptr) LZ4F_freeDecompressionContext(lz4);
    if (zstd != nullptr) ZSTD_freeDCtx(zstd);
  }
};

ChunkDecompressor::ChunkDecompressor() : contexts_(std::make_unique<Contexts>()) {}
ChunkDecompressor::~ChunkDecompressor() = default;

bool ChunkDecompressor::IsSupported(const std::string& compression) {
  return compression.empty() || compression == "lz4" || compression == "zstd";
}

bool ChunkDecompressor::Decompress(const std::string& compression, const std::uint8_t* data,
                                   std::size_t size, std::uint64_t expected_size,
                                   std::vector<std::uint8_t>* out, std::string* why) {
  if (compression.empty()) {
    if (!Finish("uncompressed", size, expected_size, false, why)) return false;
    out->assign(data, data + size);
    return true;
  }
  out->clear();
  if (expected_size == 0 && IsSupported(compression)) return true;  // an empty chunk
  if (compression == "lz4") return Lz4(data, size, expected_size, out, why);
  if (compression == "zstd") return Zstd(data, size, expected_size, out, why);
  *why = "unknown chunk compression '" + compression + "' (supported: none, lz4, zstd)";
  return false;
}

bool ChunkDecompressor::Lz4(const std::uint8_t* data, std::size_t size, std::uint64_t expected_size,
                            std::vector<std::uint8_t>* out, std::string* why) {
  if (contexts_->lz4 == nullptr &&
      LZ4F_isError(LZ4F_createDecompressionContext(&contexts_->lz4, LZ4F_VERSION))) {
    *why = "cannot create an LZ4 decompression context";
    return false;
  }
  LZ4F_resetDecompressionContext(contexts_->lz4);
  StartOutput(expected_size, size, out);
  std::size_t in = 0, produced = 0;
  // Until the input is consumed and the output not full (nothing left buffered inside).
  for (;;) {
    if (produced == out->size() && !Grow(expected_size, out)) break;
    std::size_t out_bytes = out->size() - produced, in_bytes = size - in;
    const std::size_t hint = LZ4F_decompress(contexts_->lz4, out->data() + produced, &out_bytes,
                                             data + in, &in_bytes, nullptr);
    if (LZ4F_isError(hint)) {
      *why = std::string("corrupt lz4 chunk: ") + LZ4F_getErrorName(hint);
      return false;
    }
    in += in_bytes;
    produced += out_bytes;
    if (in_bytes == 0 && out_bytes == 0) break;
    if (in == size && produced < out->size()) break;
  }
  return Finish("lz4", produced, expected_size, in < size, why);
}

bool ChunkDecompressor::Zstd(const std::uint8_t* data, std::size_t size,
                             std::uint64_t expected_size, std::vector<std::uint8_t>* out,
                             std::string* why) {
  if (contexts_->zstd == nullptr) contexts_->zstd = ZSTD_createDCtx();
  if (contexts_->zstd == nullptr) {
    *why = "cannot create a zstd decompression context";
    return false;
  }
  ZSTD_DCtx_reset(contexts_->zstd, ZSTD_reset_session_only);
  StartOutput(expected_size, size, out);
  ZSTD_inBuffer input = {data, size, 0};
  std::size_t produced = 0;
  for (;;) {
    if (produced == out->size() && !Grow(expected_size, out)) break;
    ZSTD_outBuffer output = {out->data(), out->size(), produced};
    const std::size_t before = input.pos;
    const std::size_t result = ZSTD_decompressStream(contexts_->zstd, &output, &input);
    if (ZSTD_isError(result)) {
      *why = std::string("corrupt zstd chunk: ") + ZSTD_getErrorName(result);
      return false;
    }
    const bool progress = input.pos > before || output.pos > produced;
    produced = output.pos;
    if (!progress) break;
    if (input.pos == input.size && produced < out->size()) break;
  }
  return Finish("zstd", produced, expected_size, input.pos < input.size, why);
}

}  // namespace hslam::bag
