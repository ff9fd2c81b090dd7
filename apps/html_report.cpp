#include "apps/html_report.h"

#include <fstream>
#include <iterator>
#include <sstream>

#include "core/file_io.h"

namespace hslam::apps {
namespace {

std::string Escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// RFC 4648 base64 of `bytes` (for data: URIs).
std::string Base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0u);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += two ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string Trim(const std::string& text) {
  const std::size_t begin = text.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  const std::size_t end = text.find_last_not_of(" \t");
  return text.substr(begin, end - begin + 1);
}

constexpr const char* kStyle =
    "body{font-family:sans-serif;margin:2em;color:#222;max-width:1700px}"
    "h1{margin-bottom:0}p.sub{color:#666;margin-top:.3em}"
    "dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1.5em}"
    "dt{color:#555}dd{margin:0;font-weight:bold}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:.3em .6em;"
    "text-align:right}th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}"
    "figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}"
    "figcaption{color:#555;margin-top:.3em}";

}  // namespace

std::vector<std::vector<std::string>> RowsOfMarkdownTable(const std::string& markdown) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(markdown);
  std::string line;
  bool in_table = false;
  while (std::getline(lines, line)) {
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] != '|') {
      if (in_table) break;
      continue;
    }
    in_table = true;
    if (trimmed.find_first_not_of("|-: ") == std::string::npos) continue;  // separator
    std::vector<std::string> cells;
    std::size_t start = 1;
    for (std::size_t bar; (bar = trimmed.find('|', start)) != std::string::npos; start = bar + 1) {
      std::string cell = Trim(trimmed.substr(start, bar - start));
      for (std::size_t at; (at = cell.find("**")) != std::string::npos;) cell.erase(at, 2);
      cells.push_back(cell);
    }
    rows.push_back(std::move(cells));
  }
  return rows;
}

Status FormatHtmlReport(const HtmlReport& report, std::string* html) {
  std::string out = "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" +
                    Escape(report.title) + "</title><style>" + kStyle + "</style></head><body>\n";
  out += "<h1>" + Escape(report.title) + "</h1>\n";
  if (!report.subtitle.empty()) out += "<p class=\"sub\">" + Escape(report.subtitle) + "</p>\n";
  if (!report.facts.empty()) {
    out += "<dl>\n";
    for (const auto& [label, value] : report.facts)
      out += "<dt>" + Escape(label) + "</dt><dd>" + Escape(value) + "</dd>\n";
    out += "</dl>\n";
  }
  for (const HtmlReport::Table& table : report.tables) {
    if (table.rows.empty()) continue;
    out += "<table>";
    if (!table.caption.empty()) out += "<caption>" + Escape(table.caption) + "</caption>";
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
      const char* cell = r == 0 ? "th" : "td";
      out += "<tr>";
      for (const std::string& text : table.rows[r])
        out += std::string("<") + cell + ">" + Escape(text) + "</" + cell + ">";
      out += "</tr>\n";
    }
    out += "</table>\n";
  }
  for (const HtmlReport::Image& image : report.images) {
    std::ifstream file(image.png_path, std::ios::binary);
    if (!file) return Status::InvalidInput(image.png_path + ": cannot read image for the report");
    const std::string bytes((std::istreambuf_iterator<char>(file)),
                            std::istreambuf_iterator<char>());
    out += "<figure><img src=\"data:image/png;base64," + Base64(bytes) + "\" alt=\"" +
           Escape(image.caption) + "\"><figcaption>" + Escape(image.caption) +
           "</figcaption></figure>\n";
  }
  out += "</body></html>\n";
  *html = std::move(out);
  return Status::Ok();
}

Status WriteHtmlReport(const std::string& path, const HtmlReport& report) {
  std::string html;
  if (Status status = FormatHtmlReport(report, &html); !status.ok()) return status;
  return WriteFileAtomically(path, html);
}

}  // namespace hslam::apps
