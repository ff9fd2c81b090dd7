#ifndef HSLAM_CORE_JSON_WRITER_H_
#define HSLAM_CORE_JSON_WRITER_H_

#include <string>
#include <string_view>
#include <vector>

namespace hslam {

// Builds a JSON document with indentation, for reports (report.json, --json outputs).
// Call Key() before each value inside an object; nesting is checked only in debug builds.
// Non-finite numbers are written as null (JSON has no NaN).
class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(std::string_view key);
  JsonWriter& Value(double value);
  JsonWriter& Value(int value);
  JsonWriter& Value(long long value);
  JsonWriter& Value(bool value);
  JsonWriter& Value(std::string_view value);
  JsonWriter& Value(const char* value) { return Value(std::string_view(value)); }
  JsonWriter& Null();

  // The document, with a final newline.
  std::string str() const { return out_ + "\n"; }

 private:
  void BeforeValue();
  void Newline();
  void AppendQuoted(std::string_view value);

  std::string out_;
  std::vector<bool> first_in_scope_;  // one entry per open object/array
  bool after_key_ = false;
};

}  // namespace hslam

#endif  // HSLAM_CORE_JSON_WRITER_H_
