#ifndef HSLAM_CORE_TEXT_PARSING_H_
#define HSLAM_CORE_TEXT_PARSING_H_

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace hslam {

using Tokens = std::vector<std::string_view>;

// `text` with each control character shown as \xNN, so that an error or warning quoting
// it stays one line (a token may hold a carriage return or a NUL, and yaml-cpp quotes the
// character it choked on raw).
inline std::string PrintableText(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte != 0x7f) {
      out += c;
      continue;
    }
    char escaped[8];
    std::snprintf(escaped, sizeof(escaped), "\\x%02x", byte);
    out += escaped;
  }
  return out;
}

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
