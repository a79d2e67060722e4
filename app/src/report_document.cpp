#include "ftsim/app/report_document.h"

namespace ftsim::app {
namespace {

ReportBlock block(ReportBlock::Kind kind) {
  ReportBlock b;
  b.kind = kind;
  return b;
}

// Plain text as Markdown: the characters python-markdown and GitHub read as
// markup are escaped (`|` too, for table cells).
std::string md(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '\\':
      case '*':
      case '_':
      case '`':
      case '[':
      case ']':
      case '|':
      case '#':
        out += '\\';
        out += c;
        break;
      case '<':
        out += "&lt;";
        break;
      case '&':
        out += "&amp;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string html(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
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

bool numericColumn(const ReportTable& t, std::size_t i) {
  return i < t.numeric.size() && t.numeric[i];
}

constexpr const char* kStyle = R"(
body { font-family: "Liberation Sans", Arial, Helvetica, sans-serif; max-width: 72rem;
       margin: 1.5rem auto; padding: 0 1rem; color: #1d1d1d; line-height: 1.45; }
h1 { font-size: 1.6rem; margin-bottom: 0.3rem; }
h2 { font-size: 1.25rem; margin-top: 2.2rem; border-bottom: 1px solid #ccc; }
figure { margin: 1rem 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.9rem; color: #555; }
table { border-collapse: collapse; margin: 0.8rem 0; font-size: 0.88rem; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.5rem; vertical-align: top; }
th { background: #f0f0f0; text-align: left; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
pre { background: #f6f6f6; padding: 0.6rem; overflow-x: auto; font-size: 0.8rem; }
nav ul { columns: 2; list-style: none; padding-left: 0; }
summary { cursor: pointer; color: #2a5db0; }
)";

}  // namespace

ReportSection& ReportSection::paragraph(std::string text) {
  ReportBlock b = block(ReportBlock::Kind::kParagraph);
  b.text = std::move(text);
  blocks.push_back(std::move(b));
  return *this;
}

ReportSection& ReportSection::figure(ReportFigure f) {
  ReportBlock b = block(ReportBlock::Kind::kFigure);
  b.figure = std::move(f);
  blocks.push_back(std::move(b));
  return *this;
}

ReportSection& ReportSection::table(ReportTable t) {
  ReportBlock b = block(ReportBlock::Kind::kTable);
  b.table = std::move(t);
  blocks.push_back(std::move(b));
  return *this;
}

ReportSection& ReportSection::preformatted(std::string text, std::string summary) {
  ReportBlock b = block(ReportBlock::Kind::kPreformatted);
  b.text = std::move(text);
  b.summary = std::move(summary);
  blocks.push_back(std::move(b));
  return *this;
}

ReportSection& ReportSection::links(std::string lead,
                                    std::vector<std::pair<std::string, std::string>> l) {
  ReportBlock b = block(ReportBlock::Kind::kLinks);
  b.text = std::move(lead);
  b.links = std::move(l);
  blocks.push_back(std::move(b));
  return *this;
}

std::string reportMarkdown(const ReportDocument& d) {
  std::string s = "# " + md(d.title) + "\n\n" + md(d.lead) + "\n";
  for (const ReportSection& sec : d.sections) {
    s += "\n## " + md(sec.title) + "\n";
    for (const ReportBlock& b : sec.blocks) {
      s += "\n";
      switch (b.kind) {
        case ReportBlock::Kind::kParagraph:
          s += md(b.text) + "\n";
          break;
        case ReportBlock::Kind::kFigure:
          s += "![" + md(b.figure.alt) + "](" + b.figure.file + ")\n\n*" + md(b.figure.caption) +
               "*\n";
          break;
        case ReportBlock::Kind::kTable: {
          const ReportTable& t = b.table;
          s += "|";
          for (const std::string& h : t.header) s += " " + md(h) + " |";
          s += "\n|";
          for (std::size_t i = 0; i < t.header.size(); ++i)
            s += numericColumn(t, i) ? "---:|" : "---|";
          s += "\n";
          for (const auto& row : t.rows) {
            s += "|";
            for (const std::string& c : row) s += " " + md(c) + " |";
            s += "\n";
          }
          break;
        }
        case ReportBlock::Kind::kPreformatted: {
          // A fence longer than any run of backticks inside.
          std::string fence = "```";
          while (b.text.find(fence) != std::string::npos) fence += '`';
          if (!b.summary.empty()) s += md(b.summary) + ":\n\n";
          s += fence + "\n" + b.text + (b.text.ends_with('\n') ? "" : "\n") + fence + "\n";
          break;
        }
        case ReportBlock::Kind::kLinks: {
          s += md(b.text);
          for (std::size_t i = 0; i < b.links.size(); ++i)
            s += std::string(i ? ", " : " ") + "[" + md(b.links[i].first) + "](" +
                 b.links[i].second + ")";
          s += "\n";
          break;
        }
      }
    }
  }
  return s;
}

std::string reportHtml(const ReportDocument& d) {
  std::string s =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
      html(d.title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n<h1>" +
      html(d.title) + "</h1>\n<p>" + html(d.lead) + "</p>\n<nav><ul>\n";
  for (const ReportSection& sec : d.sections)
    s += "<li><a href=\"#" + html(sec.id) + "\">" + html(sec.title) + "</a></li>\n";
  s += "</ul></nav>\n";
  for (const ReportSection& sec : d.sections) {
    s += "<section id=\"" + html(sec.id) + "\">\n<h2>" + html(sec.title) + "</h2>\n";
    for (const ReportBlock& b : sec.blocks) {
      switch (b.kind) {
        case ReportBlock::Kind::kParagraph:
          s += "<p>" + html(b.text) + "</p>\n";
          break;
        case ReportBlock::Kind::kFigure:
          s += "<figure><img src=\"" + html(b.figure.file) + "\" alt=\"" + html(b.figure.alt) +
               "\"><figcaption>" + html(b.figure.caption) + "</figcaption></figure>\n";
          break;
        case ReportBlock::Kind::kTable: {
          const ReportTable& t = b.table;
          s += "<table>\n<thead><tr>";
          for (const std::string& h : t.header) s += "<th>" + html(h) + "</th>";
          s += "</tr></thead>\n<tbody>\n";
          for (const auto& row : t.rows) {
            s += "<tr>";
            for (std::size_t i = 0; i < row.size(); ++i)
              s += (numericColumn(t, i) ? "<td class=\"n\">" : "<td>") + html(row[i]) + "</td>";
            s += "</tr>\n";
          }
          s += "</tbody>\n</table>\n";
          break;
        }
        case ReportBlock::Kind::kPreformatted:
          if (b.summary.empty())
            s += "<pre>" + html(b.text) + "</pre>\n";
          else
            s += "<details><summary>" + html(b.summary) + "</summary><pre>" + html(b.text) +
                 "</pre></details>\n";
          break;
        case ReportBlock::Kind::kLinks:
          s += "<p>" + html(b.text);
          for (std::size_t i = 0; i < b.links.size(); ++i)
            s += std::string(i ? ", " : " ") + "<a href=\"" + html(b.links[i].second) + "\">" +
                 html(b.links[i].first) + "</a>";
          s += "</p>\n";
          break;
      }
    }
    s += "</section>\n";
  }
  return s + "</body>\n</html>\n";
}

std::vector<std::string> referencedFiles(const ReportDocument& d) {
  std::vector<std::string> files;
  for (const ReportSection& sec : d.sections)
    for (const ReportBlock& b : sec.blocks) {
      if (b.kind == ReportBlock::Kind::kFigure) files.push_back(b.figure.file);
      if (b.kind == ReportBlock::Kind::kLinks)
        for (const auto& l : b.links) files.push_back(l.second);
    }
  return files;
}

}  // namespace ftsim::app
