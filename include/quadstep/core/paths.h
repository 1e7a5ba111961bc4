#pragma once
// Where the data folders (models/, terrains/, config/) are found: $QUADSTEP_ROOT if set,
// otherwise the source tree the binary was built from.
#include <filesystem>
#include <string>

namespace quadstep {

std::filesystem::path data_root();
// data_root() / relative; no existence check.
std::filesystem::path data_path(const std::string& relative);

// Writes `contents` to `path` through a temporary name in the same folder and renames it,
// so a reader never sees a half-written file.
void write_file_atomic(const std::filesystem::path& path, const std::string& contents);
// The temporary name write_file_atomic uses for `path`: ".NAME.tmpPID" in the same folder.
std::filesystem::path temporary_name(const std::filesystem::path& path);

}  // namespace quadstep
