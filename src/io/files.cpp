#include "io/files.hpp"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "core/error.hpp"

namespace celldry {

void write_file_atomic(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  const fs::path tmp = target.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw IoError(fmt::format("cannot write '{}': cannot open '{}'", path, tmp.string()));
    f << text;
    f.flush();
    if (!f) throw IoError(fmt::format("cannot write '{}': write to '{}' failed", path, tmp.string()));
  }
  fs::rename(tmp, target, ec);
  if (ec) throw IoError(fmt::format("cannot write '{}': rename failed: {}", path, ec.message()));
}

}  // namespace celldry
