#ifndef HSLAM_BAG_CDR_READER_H_
#define HSLAM_BAG_CDR_READER_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hslam::bag {

// Reads one CDR-encoded ROS 2 message (OMG XCDR version 1, "plain CDR", as ROS 2's
// rmw layers write it): a 4-byte encapsulation header (representation 0x0000 big endian
// or 0x0001 little endian, two option bytes), then the fields, each aligned to its own
// size (8 at most) counted from the end of the header. Every read is bounds-checked: a
// read past the end, or a sequence longer than the bytes left, sets a sticky error that
// names the field and the offset, and every later read fails too. Nothing is undefined
// behaviour, whatever the bytes.
class CdrReader {
 public:
  // `data` must outlive the reader. A bad or unsupported header is an error at once.
  CdrReader(const std::uint8_t* data, std::size_t size);

  bool ok() const { return error_.empty(); }
  // "CDR overrun reading FIELD: needs N bytes at offset O, the message has S" or the
  // header's reason; empty while ok().
  const std::string& error() const { return error_; }
  bool big_endian() const { return big_endian_; }
  // Bytes of the message (header included) read so far.
  std::size_t offset() const { return offset_; }

  // Each returns false (and leaves *value as it was) once an error is set. `field` names
  // what is read, for the error ("ranges", "header.frame_id").
  bool Uint8(const char* field, std::uint8_t* value);
  bool Int32(const char* field, std::int32_t* value);
  bool Uint32(const char* field, std::uint32_t* value);
  bool Float32(const char* field, float* value);
  bool Float64(const char* field, double* value);
  // A string: uint32 length counting the terminating NUL, the bytes, the NUL.
  bool String(const char* field, std::string* value);
  // A sequence<float32>: uint32 count, then the values.
  bool Float32Sequence(const char* field, std::vector<float>* values);
  // Skips a sequence of `element_size`-byte primitives (uint32 count, values).
  bool SkipSequence(const char* field, std::size_t element_size);
  // `count` float64 in a row (a fixed array such as a covariance).
  bool Float64Array(const char* field, double* values, std::size_t count);
  // Reads a sequence's uint32 element count and checks that `count * min_element_size`
  // bytes are left, so that a hostile count cannot make the caller allocate.
  bool SequenceLength(const char* field, std::size_t min_element_size, std::uint32_t* count);

 private:
  // Aligns to `alignment` and checks that `size` bytes follow; false (error set) if not.
  bool Reserve(const char* field, std::size_t alignment, std::size_t size);
  bool Fail(const char* field, std::size_t needed);
  template <typename T>
  bool Primitive(const char* field, T* value);

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t offset_ = 0;
  bool big_endian_ = false;
  std::string error_;
};

}  // namespace hslam::bag

#endif  // HSLAM_BAG_CDR_READER_H_
