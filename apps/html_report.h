#ifndef HSLAM_APPS_HTML_REPORT_H_
#define HSLAM_APPS_HTML_REPORT_H_

#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace hslam::apps {

// A self-contained HTML page for a run or a comparison: headline numbers, tables and the
// images embedded as data URIs, so the one file can be mailed or archived.
struct HtmlReport {
  std::string title;
  std::string subtitle;
  // Headline numbers, in order: (label, value).
  std::vector<std::pair<std::string, std::string>> facts;
  // Tables: a caption and rows of cells, the first row the header.
  struct Table {
    std::string caption;
    std::vector<std::vector<std::string>> rows;
  };
  std::vector<Table> tables;
  // PNG files to embed, with captions.
  struct Image {
    std::string caption;
    std::string png_path;
  };
  std::vector<Image> images;
};

// The rows of the first markdown table (lines starting with '|') in `markdown`, without
// the |---| separator line; cells trimmed, ** markers removed.
std::vector<std::vector<std::string>> RowsOfMarkdownTable(const std::string& markdown);

// The page (text is HTML-escaped; a missing or unreadable image is an error naming it).
Status FormatHtmlReport(const HtmlReport& report, std::string* html);
// Formats and writes it atomically.
Status WriteHtmlReport(const std::string& path, const HtmlReport& report);

}  // namespace hslam::apps

#endif  // HSLAM_APPS_HTML_REPORT_H_
