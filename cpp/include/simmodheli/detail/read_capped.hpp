#pragma once
// A file read whole with a size cap: /dev/zero or a large file given by mistake is refused
// after cap + 1 bytes instead of growing until the process is killed.
#include <cstddef>
#include <fstream>
#include <stdexcept>
#include <string>

namespace simmodheli::detail {

/// The bytes of `path`; std::invalid_argument "<who>: <path> is larger than <cap> bytes,
/// not <what>" beyond `max_bytes`, "<who>: cannot open <path>" when it cannot be opened.
inline std::string read_capped(const std::string& path, std::size_t max_bytes, const std::string& who,
                               const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(who + ": cannot open " + path);
  std::string text;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk), in.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw std::invalid_argument(who + ": " + path + " is larger than " + std::to_string(max_bytes) + " bytes, not " +
                                  what);
  }
  return text;
}

}  // namespace simmodheli::detail
