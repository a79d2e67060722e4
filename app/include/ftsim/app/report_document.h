// The report a reviewer reads (`ftsim report`), as a document model written
// out twice: as Markdown (report.md) and as one self-contained HTML page
// (index.html: inline CSS, figures as files beside it, no script, no
// network). The text is plain: both writers escape it.
//
// Value types; pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

namespace ftsim::app {

struct ReportTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  ///< each as long as header
  std::vector<bool> numeric;                   ///< per column: right-aligned; may be empty
};

struct ReportFigure {
  std::string file;     ///< relative to the report's directory, e.g. "figures/trade.png"
  std::string alt;      ///< what it shows, for a reader without the image
  std::string caption;  ///< one line under it
};

/// One block of a section, in order.
struct ReportBlock {
  enum class Kind { kParagraph, kFigure, kTable, kPreformatted, kLinks };
  Kind kind = Kind::kParagraph;
  std::string text;     ///< paragraph, preformatted text, or the links' lead-in
  std::string summary;  ///< preformatted: when given, HTML folds it under this line (<details>)
  ReportFigure figure;
  ReportTable table;
  std::vector<std::pair<std::string, std::string>> links;  ///< (label, relative path)
};

struct ReportSection {
  std::string id;  ///< HTML anchor, e.g. "trade"
  std::string title;
  std::vector<ReportBlock> blocks;

  ReportSection() = default;
  ReportSection(std::string id_, std::string title_)
      : id(std::move(id_)), title(std::move(title_)) {}

  ReportSection& paragraph(std::string text);
  ReportSection& figure(ReportFigure f);
  ReportSection& table(ReportTable t);
  ReportSection& preformatted(std::string text, std::string summary = "");
  ReportSection& links(std::string lead, std::vector<std::pair<std::string, std::string>> links);
};

struct ReportDocument {
  std::string title;
  std::string lead;  ///< the paragraph under the title
  std::vector<ReportSection> sections;
};

/// The document as Markdown (GitHub/python-markdown tables, images by path).
std::string reportMarkdown(const ReportDocument& d);
/// The document as one HTML page: a contents list linking each section,
/// inline CSS, <img> elements referring to the figure files; no script.
std::string reportHtml(const ReportDocument& d);

/// Every file the document refers to (figures and links), in order.
std::vector<std::string> referencedFiles(const ReportDocument& d);

}  // namespace ftsim::app
