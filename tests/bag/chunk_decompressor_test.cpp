#include "bag/chunk_decompressor.h"

#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zstd.h>

#include <string>
#include <vector>

namespace hslam::bag {
namespace {

std::vector<std::uint8_t> Records(std::size_t size) {
  std::vector<std::uint8_t> data(size);
  for (std::size_t i = 0; i < size; ++i) data[i] = std::uint8_t((i * 7) % 251 + (i / 1000) % 3);
  return data;
}

std::vector<std::uint8_t> Lz4Frame(const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> out(LZ4F_compressFrameBound(data.size(), nullptr));
  out.resize(LZ4F_compressFrame(out.data(), out.size(), data.data(), data.size(), nullptr));
  return out;
}

std::vector<std::uint8_t> ZstdFrame(const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> out(ZSTD_compressBound(data.size()));
  out.resize(ZSTD_compress(out.data(), out.size(), data.data(), data.size(), 3));
  return out;
}

// Larger than the first output buffer (1 MiB), so the output grows while it streams.
TEST(ChunkDecompressorTest, DecompressesLz4AndZstdFramesOfAnySize) {
  ChunkDecompressor decompressor;
  for (const std::size_t size : {std::size_t(1), std::size_t(5000), std::size_t(3) << 20}) {
    const std::vector<std::uint8_t> data = Records(size);
    std::vector<std::uint8_t> out;
    std::string why;
    const std::vector<std::uint8_t> lz4 = Lz4Frame(data), zstd = ZstdFrame(data);
    ASSERT_TRUE(decompressor.Decompress("lz4", lz4.data(), lz4.size(), size, &out, &why)) << why;
    EXPECT_EQ(out, data);
    ASSERT_TRUE(decompressor.Decompress("zstd", zstd.data(), zstd.size(), size, &out, &why)) << why;
    EXPECT_EQ(out, data);
    ASSERT_TRUE(decompressor.Decompress("", data.data(), data.size(), size, &out, &why)) << why;
    EXPECT_EQ(out, data);
  }
}

TEST(ChunkDecompressorTest, AWrongSizeCorruptDataOrUnknownCompressionIsAnError) {
  ChunkDecompressor decompressor;
  const std::vector<std::uint8_t> data = Records(10000);
  std::vector<std::uint8_t> out;
  std::string why;
  const std::vector<std::uint8_t> zstd = ZstdFrame(data);
  EXPECT_FALSE(decompressor.Decompress("zstd", zstd.data(), zstd.size(), 9999, &out, &why));
  EXPECT_NE(why.find("header says 9999"), std::string::npos) << why;
  // A header that claims far more than the data holds costs no memory it does not fill.
  EXPECT_FALSE(decompressor.Decompress("zstd", zstd.data(), zstd.size(), 1ull << 40, &out, &why));
  EXPECT_LT(out.capacity(), std::size_t(64) << 20);
  std::vector<std::uint8_t> lz4 = Lz4Frame(data);
  for (std::size_t i = 12; i < lz4.size(); i += 17) lz4[i] ^= 0x5a;
  EXPECT_FALSE(decompressor.Decompress("lz4", lz4.data(), lz4.size(), data.size(), &out, &why));
  EXPECT_FALSE(decompressor.Decompress("", data.data(), data.size(), 5, &out, &why));
  EXPECT_FALSE(decompressor.Decompress("bz2", data.data(), data.size(), 5, &out, &why));
  EXPECT_NE(why.find("unknown chunk compression 'bz2'"), std::string::npos) << why;
  EXPECT_FALSE(ChunkDecompressor::IsSupported("brotli"));
}

}  // namespace
}  // namespace hslam::bag
