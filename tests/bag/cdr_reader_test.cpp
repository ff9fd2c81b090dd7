#include "bag/cdr_reader.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace hslam::bag {
namespace {

// A CDR message built by hand: header, then fields with XCDR1 alignment counted from the
// end of the header.
class CdrBuilder {
 public:
  explicit CdrBuilder(bool big_endian) : big_endian_(big_endian) {
    bytes_ = {0, std::uint8_t(big_endian ? 0 : 1), 0, 0};
  }
  template <typename T>
  CdrBuilder& Add(T value) {
    while ((bytes_.size() - 4) % sizeof(T) != 0) bytes_.push_back(0xAA);  // padding
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T); ++i)
      bytes_.push_back(raw[big_endian_ ? sizeof(T) - 1 - i : i]);  // host is little endian
    return *this;
  }
  CdrBuilder& Text(const std::string& text) {
    Add<std::uint32_t>(text.size() + 1);
    bytes_.insert(bytes_.end(), text.begin(), text.end());
    bytes_.push_back(0);
    return *this;
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  bool big_endian_;
  std::vector<std::uint8_t> bytes_;
};

void ExpectFields(bool big_endian) {
  CdrBuilder builder(big_endian);
  builder.Add<std::uint8_t>(7)
      .Add<double>(-2.5)  // aligned to 8 after the header: 7 padding bytes
      .Text("laser")
      .Add<std::int32_t>(-42)
      .Add<std::uint32_t>(3)  // a float sequence of 3
      .Add<float>(1.5f)
      .Add<float>(-0.25f)
      .Add<float>(1e30f);
  const std::vector<std::uint8_t>& bytes = builder.bytes();
  CdrReader cdr(bytes.data(), bytes.size());
  ASSERT_TRUE(cdr.ok()) << cdr.error();
  EXPECT_EQ(cdr.big_endian(), big_endian);
  std::uint8_t u8 = 0;
  double f64 = 0;
  std::string text;
  std::int32_t i32 = 0;
  std::vector<float> values;
  EXPECT_TRUE(cdr.Uint8("a", &u8));
  EXPECT_TRUE(cdr.Float64("b", &f64));
  EXPECT_EQ(cdr.offset(), 4u + 16u);
  EXPECT_TRUE(cdr.String("c", &text));
  EXPECT_TRUE(cdr.Int32("d", &i32));
  EXPECT_TRUE(cdr.Float32Sequence("e", &values));
  EXPECT_TRUE(cdr.ok()) << cdr.error();
  EXPECT_EQ(u8, 7);
  EXPECT_EQ(f64, -2.5);
  EXPECT_EQ(text, "laser");
  EXPECT_EQ(i32, -42);
  EXPECT_EQ(values, (std::vector<float>{1.5f, -0.25f, 1e30f}));
  EXPECT_EQ(cdr.offset(), bytes.size());
}

TEST(CdrReaderTest, ReadsLittleEndianFieldsWithAlignmentFromTheHeader) { ExpectFields(false); }
TEST(CdrReaderTest, ReadsBigEndianFieldsAsTheHeaderSays) { ExpectFields(true); }

TEST(CdrReaderTest, AnOverrunIsAnErrorNamingTheFieldAndLaterReadsFail) {
  CdrBuilder builder(false);
  builder.Add<std::uint32_t>(1).Add<std::uint16_t>(2);  // 6 bytes of body
  const std::vector<std::uint8_t>& bytes = builder.bytes();
  CdrReader cdr(bytes.data(), bytes.size());
  std::uint32_t a = 0, b = 99;
  EXPECT_TRUE(cdr.Uint32("first", &a));
  EXPECT_FALSE(cdr.Uint32("angle_max", &b));
  EXPECT_EQ(b, 99u);  // untouched
  EXPECT_FALSE(cdr.ok());
  EXPECT_EQ(cdr.error(),
            "CDR overrun reading angle_max: needs 4 bytes at offset 8, the message has 10");
  EXPECT_FALSE(cdr.Uint32("later", &a));
  EXPECT_NE(cdr.error().find("angle_max"), std::string::npos);  // the first error is kept
}

// A hostile element count is refused before anything is allocated for it.
TEST(CdrReaderTest, ASequenceLongerThanTheMessageIsAnOverrun) {
  CdrBuilder builder(false);
  builder.Add<std::uint32_t>(0xFFFFFFF0u).Add<float>(1.0f);
  const std::vector<std::uint8_t>& bytes = builder.bytes();
  CdrReader cdr(bytes.data(), bytes.size());
  std::vector<float> ranges;
  EXPECT_FALSE(cdr.Float32Sequence("ranges", &ranges));
  EXPECT_TRUE(ranges.empty());
  EXPECT_NE(cdr.error().find("CDR overrun reading ranges: 4294967280 elements"), std::string::npos)
      << cdr.error();
  CdrReader strings(bytes.data(), bytes.size());
  std::string text;
  EXPECT_FALSE(strings.String("header.frame_id", &text));
  EXPECT_NE(strings.error().find("header.frame_id"), std::string::npos);
}

TEST(CdrReaderTest, AShortOrUnsupportedHeaderIsAnError) {
  const std::uint8_t short_header[] = {0, 1};
  EXPECT_NE(CdrReader(short_header, 2).error().find("no 4-byte header"), std::string::npos);
  const std::uint8_t xcdr2[] = {0, 7, 0, 0, 1, 2, 3, 4};
  CdrReader cdr(xcdr2, sizeof(xcdr2));
  EXPECT_FALSE(cdr.ok());
  EXPECT_NE(cdr.error().find("unsupported CDR encapsulation 0x0007"), std::string::npos);
  std::uint32_t value = 0;
  EXPECT_FALSE(cdr.Uint32("x", &value));
  EXPECT_FALSE(CdrReader(nullptr, 0).ok());
}

}  // namespace
}  // namespace hslam::bag
