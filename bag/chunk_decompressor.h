#ifndef HSLAM_BAG_CHUNK_DECOMPRESSOR_H_
#define HSLAM_BAG_CHUNK_DECOMPRESSOR_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hslam::bag {

// Decompresses the records of an MCAP chunk: compression "" (stored), "lz4" (LZ4 frame
// format, liblz4) or "zstd" (a Zstandard frame, libzstd). Streams into the output, which
// grows only as far as the data really decompresses: a chunk that claims a huge size
// costs no memory it does not fill. Keeps its decompression contexts between chunks.
class ChunkDecompressor {
 public:
  ChunkDecompressor();
  ~ChunkDecompressor();
  ChunkDecompressor(const ChunkDecompressor&) = delete;
  ChunkDecompressor& operator=(const ChunkDecompressor&) = delete;

  static bool IsSupported(const std::string& compression);

  // Replaces *out with the `expected_size` bytes that `data` decompresses to. False with
  // the reason in *why on an unknown compression, corrupt data, or a size that is not
  // `expected_size`.
  bool Decompress(const std::string& compression, const std::uint8_t* data, std::size_t size,
                  std::uint64_t expected_size, std::vector<std::uint8_t>* out, std::string* why);

 private:
  bool Lz4(const std::uint8_t* data, std::size_t size, std::uint64_t expected_size,
           std::vector<std::uint8_t>* out, std::string* why);
  bool Zstd(const std::uint8_t* data, std::size_t size, std::uint64_t expected_size,
            std::vector<std::uint8_t>* out, std::string* why);

  struct Contexts;
  std::unique_ptr<Contexts> contexts_;
};

}  // namespace hslam::bag

#endif  // HSLAM_BAG_CHUNK_DECOMPRESSOR_H_
