// Runs the built `drape` binary (DRAPE_BINARY, set by tests/CMakeLists.txt)
// with arguments, for the end-to-end tests of tests/cli and tests/sketch.
#pragma once
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace drape::testing {

struct Result {
  int code = 0;
  std::string out;  // stdout and stderr together
};

inline Result drape(const std::string& args) {
  std::string cmd = std::string(DRAPE_BINARY) + " " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace drape::testing
