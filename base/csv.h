// CSV records (RFC 4180), format only: fields separated by commas, optionally quoted ("" inside
// quotes is a quote, quoted fields may span lines). The thesis placement CSV
// (reasoner/csv.h) and the footprint tables (learner/evaluate.h) are read through it.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace placekb {

// One record split into fields; line is the 1-based line it starts on.
struct CsvRecord {
  std::vector<std::string> fields;
  size_t line = 0;
};

// Every record of text (a leading UTF-8 byte order mark is skipped; a blank line is no
// record). name is the file name for messages: Error(InvalidInput) "NAME:LINE:
// unterminated quote" for a broken quote.
std::vector<CsvRecord> parse_csv(std::string_view text, std::string_view name);

// s as one field: quoted (with quotes doubled) when it holds a comma, quote or line break.
std::string csv_field(std::string_view s);

}  // namespace placekb
