#include "text_scan.h"

#include <cctype>
#include <charconv>
#include <limits>

namespace pcl_spinrec::io_detail {
namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
bool isSpace(char c) { return isBlank(c) || c == '\n'; }

// from_chars rejects a leading '+', which some exporters write.
std::string_view dropPlus(std::string_view token) {
  return (token.size() > 1 && token[0] == '+') ? token.substr(1) : token;
}

}  // namespace

bool LineReader::next(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  std::size_t end = text_.find('\n', pos_);
  if (end == std::string_view::npos) end = text_.size();
  line = text_.substr(pos_, end - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = end + 1;
  ++line_number_;
  return true;
}

bool TokenReader::next(std::string_view& token) {
  while (pos_ < text_.size() && isSpace(text_[pos_])) ++pos_;
  if (pos_ >= text_.size()) return false;
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
  token = text_.substr(start, pos_ - start);
  return true;
}

bool TokenReader::atEnd() {
  while (pos_ < text_.size() && isSpace(text_[pos_])) ++pos_;
  return pos_ >= text_.size();
}

void splitTokens(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isBlank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !isBlank(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

std::string_view stripComment(std::string_view line) {
  const std::size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

bool parseDouble(std::string_view token, double& value) {
  token = dropPlus(token);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec == std::errc::result_out_of_range) {
    // Overflowing literals ("1e999") are infinite coordinates: dropped and counted later.
    value = token[0] == '-' ? -std::numeric_limits<double>::infinity()
                            : std::numeric_limits<double>::infinity();
    return true;
  }
  return ec == std::errc() && end == token.data() + token.size();
}

bool parseFloat(std::string_view token, float& value) {
  double d = 0.0;
  if (!parseDouble(token, d)) return false;
  value = static_cast<float>(d);
  return true;
}

bool parseInt(std::string_view token, long long& value) {
  token = dropPlus(token);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}

bool looksLikeText(std::string_view bytes) {
  const std::size_t n = std::min<std::size_t>(bytes.size(), 4096);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if (c < 0x20 && !isSpace(static_cast<char>(c))) return false;
  }
  return true;
}

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

std::string quoteToken(std::string_view token) {
  std::string out = "'";
  for (char c : token.substr(0, 32)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (token.size() > 32) out += "...";
  return out + "'";
}

}  // namespace pcl_spinrec::io_detail
