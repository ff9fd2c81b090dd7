#ifndef HSLAM_CORE_TEXT_PARSING_H_
#define HSLAM_CORE_TEXT_PARSING_H_

#include <charconv>
#include <cmath>
#include <string_view>
#include <vector>

namespace hslam {

using Tokens = std::vector<std::string_view>;

// Splits on spaces and tabs into `tokens` (views into `line`), reusing its storage.
inline void Tokenize(std::string_view line, Tokens* tokens) {
  tokens->clear();
  size_t i = 0;
  const size_t n = line.size();
  while (i < n) {
    while (i < n && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < n && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) tokens->push_back(line.substr(start, i - start));
  }
}

// Locale-independent number parsing of a whole token; "nan"/"inf" parse as such.
inline bool ParseDouble(std::string_view token, double* value) {
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  return ec == std::errc() && ptr == end;
}

inline bool ParseFiniteDouble(std::string_view token, double* value) {
  return ParseDouble(token, value) && std::isfinite(*value);
}

inline bool ParseInt(std::string_view token, int* value) {
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  return ec == std::errc() && ptr == end;
}

}  // namespace hslam

#endif  // HSLAM_CORE_TEXT_PARSING_H_
