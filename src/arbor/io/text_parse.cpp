#include "arbor/io/text_parse.hpp"

#include "arbor/io/atomic_file.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <system_error>

#include "arbor/core/se3.hpp"
#include "arbor/io/error.hpp"

namespace arbor::io {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Tokens are quoted in messages; a binary file could make them huge, so long ones are cut.
std::string quoted(std::string_view token) {
  constexpr std::size_t max_shown = 40;
  std::string s(token.substr(0, max_shown));
  if (token.size() > max_shown) s += "...";
  return "'" + s + "'";
}

}  // namespace

LineReader::LineReader(const std::filesystem::path& file) : file_(file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw FileError(file, "", "is a directory, expected a text file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(file, "", "cannot open for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw FileError(file, "", "read failed");
  text_ = buffer.str();
  constexpr std::string_view bom = "\xEF\xBB\xBF";
  if (std::string_view(text_).substr(0, bom.size()) == bom) pos_ = bom.size();
}

bool LineReader::next(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  const std::size_t end = text_.find('\n', pos_);
  const std::size_t stop = end == std::string::npos ? text_.size() : end;
  line = std::string_view(text_).substr(pos_, stop - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = end == std::string::npos ? text_.size() : end + 1;
  ++line_number_;
  return true;
}

bool LineReader::only_blank_lines_remain() const {
  for (std::size_t i = pos_; i < text_.size(); ++i) {
    if (text_[i] != '\n' && !is_space(text_[i])) return false;
  }
  return true;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

bool is_blank(std::string_view line) { return trim(line).empty(); }

bool is_comment(std::string_view line, char comment) {
  const std::string_view t = trim(line);
  return !t.empty() && t.front() == comment;
}

std::vector<std::string_view> split_whitespace(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

std::vector<std::string_view> split_fields(std::string_view line, char delimiter) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(delimiter, start);
    if (end == std::string_view::npos) {
      fields.push_back(line.substr(start));
      return fields;
    }
    fields.push_back(line.substr(start, end - start));
    start = end + 1;
  }
}

double parse_finite_double(std::string_view token, const std::filesystem::path& file, std::size_t line_number,
                           std::string_view what) {
  std::string_view digits = token;
  // from_chars rejects a leading '+', which printf("%+f") and some exporters write.
  if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-' && digits[1] != '+')
    digits.remove_prefix(1);
  double value = 0.0;
  const char* first = digits.data();
  const char* last = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(first, last, value, std::chars_format::general);
  if (digits.empty() || ec != std::errc() || ptr != last || !std::isfinite(value)) {
    throw FormatError(file, at_line(line_number),
                      "expected a finite number for " + std::string(what) + ", found " + quoted(token));
  }
  return value;
}

std::vector<double> parse_numbers(std::string_view line, const std::filesystem::path& file,
                                  std::size_t line_number) {
  const std::vector<std::string_view> tokens = split_whitespace(line);
  std::vector<double> values;
  values.reserve(tokens.size());
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    values.push_back(parse_finite_double(tokens[i], file, line_number, "column " + std::to_string(i + 1)));
  }
  return values;
}

std::vector<double> parse_numbers_exact(std::string_view line, std::size_t expected,
                                        const std::filesystem::path& file, std::size_t line_number) {
  // Count first so a short line reports the column count rather than a parse error in column 1.
  const std::size_t found = split_whitespace(line).size();
  if (found != expected) {
    throw FormatError(file, at_line(line_number),
                      "expected " + std::to_string(expected) + (expected == 1 ? " column" : " columns") +
                          ", found " + std::to_string(found));
  }
  return parse_numbers(line, file, line_number);
}

Eigen::Isometry3d checked_isometry_from_3x4(const double* v12, const std::filesystem::path& file,
                                            std::size_t line_number) {
  Eigen::Isometry3d T = isometry_from_row_major_3x4(v12);
  const Eigen::Matrix3d R = T.linear();
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!(error < 1e-3) || R.determinant() <= 0.0) {
    char detail[96];
    std::snprintf(detail, sizeof(detail), " (|R^T R - I| = %.3g, det = %.3g)", error, R.determinant());
    throw FormatError(file, at_line(line_number), std::string("rotation is not orthonormal") + detail);
  }
  T.linear() = orthonormalise(R);
  return T;
}

std::string format_round_trip(double value) {
  std::array<char, 64> buffer{};
  const auto [ptr, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  if (ec != std::errc()) return std::to_string(value);  // cannot happen with 64 chars; keeps a value
  return std::string(buffer.data(), ptr);
}

std::string format_fixed(double value, int decimals) {
  std::array<char, 512> buffer{};
  const int n = std::snprintf(buffer.data(), buffer.size(), "%.*f", decimals, value);
  if (n < 0) return std::string();
  return std::string(buffer.data(), std::min<std::size_t>(static_cast<std::size_t>(n), buffer.size() - 1));
}

void write_text_file(const std::filesystem::path& file, const std::string& text) {
  write_file_atomically(file, text);
}

}  // namespace arbor::io
