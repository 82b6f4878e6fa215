// The version of celldry that wrote a result (every result file records it).
#pragma once
#include <string>

#ifndef CELLDRY_VERSION
#define CELLDRY_VERSION "unknown"
#endif

namespace celldry {

inline std::string version_string() { return CELLDRY_VERSION; }

}  // namespace celldry
