#include "base/csv.h"

#include <fmt/format.h>

#include "base/error.h"

namespace placekb {

std::vector<CsvRecord> parse_csv(std::string_view text, std::string_view name) {
  std::vector<CsvRecord> out;
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // UTF-8 byte order mark
  size_t i = 0, line = 1;
  while (i < text.size()) {
    CsvRecord rec;
    rec.line = line;
    std::string field;
    bool has_content = false;  // any character or quote seen on this record
    for (;;) {
      if (i == text.size()) {
        rec.fields.push_back(std::move(field));
        break;
      }
      char c = text[i];
      if (c == '"' && field.empty()) {
        // A quoted field: runs to the closing quote, "" is a literal quote.
        has_content = true;
        size_t open_line = line;
        ++i;
        for (;;) {
          if (i == text.size())
            throw Error(Error::Kind::InvalidInput,
                        fmt::format("{}:{}: unterminated quote", name, open_line));
          char d = text[i++];
          if (d == '"') {
            if (i < text.size() && text[i] == '"') {
              field += '"';
              ++i;
            } else {
              break;
            }
          } else {
            if (d == '\n') ++line;
            field += d;
          }
        }
        continue;
      }
      if (c == ',') {
        has_content = true;
        rec.fields.push_back(std::move(field));
        field.clear();
        ++i;
        continue;
      }
      if (c == '\r' || c == '\n') {
        if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
        ++i;
        ++line;
        rec.fields.push_back(std::move(field));
        break;
      }
      has_content = true;
      field += c;
      ++i;
    }
    // A blank line is no record (the thesis file and most writers end with a newline).
    if (!has_content && rec.fields.size() == 1 && rec.fields[0].empty()) continue;
    out.push_back(std::move(rec));
  }
  return out;
}

std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace placekb
