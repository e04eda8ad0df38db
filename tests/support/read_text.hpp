// A test's whole-file read: the text of a file, or "" when it cannot be read.
#pragma once

#include <cstdio>
#include <string>

namespace traverse::test {

// The whole file, or "" when it cannot be read (the check then reports what is missing).
inline std::string read_text(const std::string& path) {
  std::string text;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    char buffer[4096];
    std::size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof(buffer), f)) > 0)
      text.append(buffer, n);
    std::fclose(f);
  }
  return text;
}

}  // namespace traverse::test
