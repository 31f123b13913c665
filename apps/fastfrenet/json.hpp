#pragma once
// Small JSON helpers of the fastfrenet command line (the outputs are flat: no JSON library needed).

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace fastfrenet::app {

/// Length of the valid UTF-8 sequence starting at s[i] (1-4), or 0 where the bytes are not UTF-8.
inline std::size_t utf8_sequence(const std::string& s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  const std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((b(i + k) >> 6) != 0x2) return 0;
  if (n == 2 && c < 0xC2) return 0;                                   // overlong
  if (n == 3 && c == 0xE0 && b(i + 1) < 0xA0) return 0;               // overlong
  if (n == 3 && c == 0xED && b(i + 1) >= 0xA0) return 0;              // surrogates
  if (n == 4 && (c > 0xF4 || (c == 0xF0 && b(i + 1) < 0x90) || (c == 0xF4 && b(i + 1) >= 0x90))) return 0;
  return n;
}

/// A JSON string literal; bytes that are not UTF-8 (file names may hold any) become U+FFFD, so the output is
/// always valid JSON.
inline std::string json_string(const std::string& s) {
  std::ostringstream o;
  o << '"';
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_sequence(s, i);
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (n == 0) {
      o << "\\ufffd";
      ++i;
      continue;
    }
    if (c == '"' || c == '\\') o << '\\' << c;
    else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o << buf;
    } else o << s.substr(i, n);
    i += n;
  }
  o << '"';
  return o.str();
}

/// {"median": ..., "max": ...} of a per-cycle quantity.
inline std::string stats_json(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  std::ostringstream o;
  o.precision(15);
  o << "{\"median\": " << (v.empty() ? 0.0 : v[v.size() / 2]) << ", \"max\": " << (v.empty() ? 0.0 : v.back()) << "}";
  return o.str();
}

}  // namespace fastfrenet::app
