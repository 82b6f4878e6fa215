// Writing result files so that none is ever half-written.
#pragma once
#include <string>

namespace celldry {

/// Writes text to path atomically (temporary file in the same folder, then rename); creates the
/// folder. Throws IoError.
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace celldry
