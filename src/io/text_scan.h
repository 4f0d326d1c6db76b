#pragma once
// Private helpers for the text mesh formats (OFF, OBJ, ASCII STL/PLY, legacy VTK): line and
// token scanning over an in-memory file, locale-independent number parsing.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace pcl_spinrec::io_detail {

/// Yields the lines of a buffer (without "\n" or "\r\n") and counts them from 1.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}
  bool next(std::string_view& line);
  std::size_t lineNumber() const { return line_number_; }
  /// Bytes not yet returned.
  std::string_view rest() const {
    return pos_ >= text_.size() ? std::string_view() : text_.substr(pos_);
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_number_ = 0;
};

/// Yields whitespace-separated tokens across lines.
class TokenReader {
 public:
  explicit TokenReader(std::string_view text) : text_(text) {}
  bool next(std::string_view& token);
  bool atEnd();

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
};

/// Splits on blanks (space, tab, \r, \f, \v) into `out` (cleared first).
void splitTokens(std::string_view line, std::vector<std::string_view>& out);

/// Cuts a line at the first '#' (comment) character.
std::string_view stripComment(std::string_view line);

/// Parses the whole token; accepts a leading '+', "nan" and "inf". False on any other text.
bool parseFloat(std::string_view token, float& value);
bool parseDouble(std::string_view token, double& value);
bool parseInt(std::string_view token, long long& value);

/// False when the first bytes contain NUL or other control characters: a text format's
/// extension on binary data.
bool looksLikeText(std::string_view bytes);

/// Case-insensitive equality of ASCII strings.
bool equalsIgnoreCase(std::string_view a, std::string_view b);

/// A token clipped to a readable length for error messages.
std::string quoteToken(std::string_view token);

}  // namespace pcl_spinrec::io_detail
