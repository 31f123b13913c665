#pragma once
// Small JSON helpers of the fastfrenet command line (the outputs are flat: no JSON library needed).

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace fastfrenet::app {

inline std::string json_string(const std::string& s) {
  std::ostringstream o;
  o << '"';
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') o << '\\' << c;
    else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o << buf;
    } else o << c;
  }
  o << '"';
  return o.str();
}

/// {"median": ..., "max": ...} of a per-cycle quantity.
inline std::string stats_json(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  std::ostringstream o;
  o << "{\"median\": " << (v.empty() ? 0.0 : v[v.size() / 2]) << ", \"max\": " << (v.empty() ? 0.0 : v.back()) << "}";
  return o.str();
}

}  // namespace fastfrenet::app
