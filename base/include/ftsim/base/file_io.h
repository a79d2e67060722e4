// Whole-file reads and atomic writes. An output file is written beside its
// destination and renamed into place, so a failure never leaves a
// half-written file behind and an existing file is replaced in one step.
#pragma once

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include "ftsim/base/errors.h"

namespace ftsim {

/// The file's bytes. Throws InputError naming the path if it cannot be read.
inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read file: " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return s.str();
}

/// Writes `bytes` to `path` atomically (temporary file in the same directory,
/// then rename). Throws InputError naming the path on failure.
inline void writeFileAtomically(const std::string& path, std::string_view bytes) {
  const std::filesystem::path dest(path);
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on "." + string&&.
  std::string name(1, '.');
  name += dest.filename().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  const std::filesystem::path tmp = dest.parent_path() / name;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write file: " + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw InputError(path + ": write failed: " + std::strerror(errno));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, dest, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(path + ": cannot replace file: " + ec.message());
  }
}

}  // namespace ftsim
