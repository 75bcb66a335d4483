#pragma once
// A small CSV reader for the tests (RFC 4180 quoting), independent of the library's writer.

#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mixedloop_test {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;

  bool hasColumn(const std::string& c) const
  {
    for (const auto& h : header)
      if (h == c) return true;
    return false;
  }
};

/// Splits the text of a CSV file into records of fields.
inline std::vector<std::vector<std::string>> parseCsv(const std::string& text)
{
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> rec;
  std::string field;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      rec.push_back(field);
      field.clear();
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (any || !field.empty()) {
        rec.push_back(field);
        records.push_back(rec);
      }
      rec.clear();
      field.clear();
      any = false;
    } else {
      field += c;
      any = true;
    }
  }
  if (quoted) throw std::runtime_error("unterminated quote in CSV");
  if (any || !field.empty()) {
    rec.push_back(field);
    records.push_back(rec);
  }
  return records;
}

inline std::string readFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Reads a CSV file with a header row; every row must have as many fields as the header.
inline CsvTable readCsv(const std::string& path)
{
  const auto records = parseCsv(readFile(path));
  if (records.empty()) throw std::runtime_error(path + ": empty CSV");
  CsvTable t;
  t.header = records.front();
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != t.header.size())
      throw std::runtime_error(path + ": row " + std::to_string(r) + " has " +
                               std::to_string(records[r].size()) + " fields, header has " +
                               std::to_string(t.header.size()));
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < t.header.size(); ++c) row[t.header[c]] = records[r][c];
    t.rows.push_back(row);
  }
  return t;
}

/// A number from a CSV field (throws on anything else, so that a bad cell cannot pass).
inline double toNumber(const std::string& s)
{
  std::size_t used = 0;
  const double x = std::stod(s, &used);
  if (used != s.size()) throw std::runtime_error("not a number: '" + s + "'");
  return x;
}

}  // namespace mixedloop_test
