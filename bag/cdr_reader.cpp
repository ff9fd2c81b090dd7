// CDR as OMG DDS-XTypes 1.3 §7.4.2 defines XCDR1 (and ROS 2's Fast CDR / Cyclone write it):
// primitives aligned to min(size, 8) from the first byte after the encapsulation header.
#include "bag/cdr_reader.h"

#include <cstdio>
#include <cstring>
#include <utility>

namespace hslam::bag {
namespace {

constexpr std::size_t kHeaderBytes = 4;

bool HostIsBigEndian() {
  const std::uint16_t probe = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 0;
}

template <typename T>
T ByteSwapped(T value) {
  std::uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

}  // namespace

CdrReader::CdrReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {
  if (size_ < kHeaderBytes) {
    error_ = "CDR message of " + std::to_string(size_) + " bytes has no 4-byte header";
    return;
  }
  // Representation identifier, big endian on the wire: 0x0000 CDR_BE, 0x0001 CDR_LE.
  const unsigned representation = (unsigned(data_[0]) << 8) | data_[1];
  if (representation > 1) {
    char text[96];
    std::snprintf(text, sizeof(text),
                  "unsupported CDR encapsulation 0x%04x (plain CDR 0x0000 or 0x0001 only)",
                  representation);
    error_ = text;
    return;
  }
  big_endian_ = representation == 0;
  offset_ = kHeaderBytes;
}

bool CdrReader::Fail(const char* field, std::size_t needed) {
  error_ = std::string("CDR overrun reading ") + field + ": needs " + std::to_string(needed) +
           " bytes at offset " + std::to_string(offset_) + ", the message has " +
           std::to_string(size_);
  return false;
}

bool CdrReader::Reserve(const char* field, std::size_t alignment, std::size_t size) {
  if (!ok()) return false;
  const std::size_t body = offset_ - kHeaderBytes;
  const std::size_t padding = (alignment - body % alignment) % alignment;
  if (padding > size_ - offset_) return Fail(field, padding + size);
  offset_ += padding;
  if (size > size_ - offset_) return Fail(field, size);
  return true;
}

template <typename T>
bool CdrReader::Primitive(const char* field, T* value) {
  if (!Reserve(field, sizeof(T), sizeof(T))) return false;
  T read;
  std::memcpy(&read, data_ + offset_, sizeof(T));
  offset_ += sizeof(T);
  *value = big_endian_ != HostIsBigEndian() ? ByteSwapped(read) : read;
  return true;
}

bool CdrReader::Uint8(const char* field, std::uint8_t* value) { return Primitive(field, value); }
bool CdrReader::Int32(const char* field, std::int32_t* value) { return Primitive(field, value); }
bool CdrReader::Uint32(const char* field, std::uint32_t* value) { return Primitive(field, value); }
bool CdrReader::Float32(const char* field, float* value) { return Primitive(field, value); }
bool CdrReader::Float64(const char* field, double* value) { return Primitive(field, value); }

bool CdrReader::SequenceLength(const char* field, std::size_t min_element_size,
                               std::uint32_t* count) {
  std::uint32_t read = 0;
  if (!Uint32(field, &read)) return false;
  // Alignment padding before the first element is at most 7 bytes; the elements need
  // count * size. Checked here so that the caller may reserve `count` elements.
  const std::size_t left = size_ - offset_;
  if (min_element_size > 0 && read > left / min_element_size) {
    error_ = std::string("CDR overrun reading ") + field + ": " + std::to_string(read) +
             " elements of " + std::to_string(min_element_size) + " bytes at offset " +
             std::to_string(offset_) + ", the message has " + std::to_string(size_);
    return false;
  }
  *count = read;
  return true;
}

bool CdrReader::String(const char* field, std::string* value) {
  std::uint32_t length = 0;
  if (!SequenceLength(field, 1, &length)) return false;
  if (length == 0) {  // some writers give an empty string no NUL
    value->clear();
    return true;
  }
  const char* text = reinterpret_cast<const char*>(data_ + offset_);
  // The terminating NUL is not part of the value (a missing one is tolerated).
  const std::size_t chars = text[length - 1] == '\0' ? length - 1 : length;
  value->assign(text, chars);
  offset_ += length;
  return true;
}

bool CdrReader::Float32Sequence(const char* field, std::vector<float>* values) {
  std::uint32_t count = 0;
  if (!SequenceLength(field, sizeof(float), &count)) return false;
  if (!Reserve(field, sizeof(float), std::size_t(count) * sizeof(float))) return false;
  values->resize(count);
  if (count > 0) std::memcpy(values->data(), data_ + offset_, std::size_t(count) * sizeof(float));
  offset_ += std::size_t(count) * sizeof(float);
  if (big_endian_ != HostIsBigEndian())
    for (float& value : *values) value = ByteSwapped(value);
  return true;
}

bool CdrReader::SkipSequence(const char* field, std::size_t element_size) {
  std::uint32_t count = 0;
  if (!SequenceLength(field, element_size, &count)) return false;
  if (count == 0) return true;
  if (!Reserve(field, element_size, std::size_t(count) * element_size)) return false;
  offset_ += std::size_t(count) * element_size;
  return true;
}

bool CdrReader::Float64Array(const char* field, double* values, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i)
    if (!Float64(field, &values[i])) return false;
  return true;
}

}  // namespace hslam::bag
