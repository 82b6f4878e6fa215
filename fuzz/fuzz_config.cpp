// libFuzzer target for the configuration reader: any bytes as a TOML file, optionally followed by
// "\n---\n" and one `key=value` override per line. The reader must either return valid parameters
// or throw InputError with a message; anything else (a crash, another exception, a sanitizer
// report, a validated value out of its bounds) is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "config/params.hpp"
#include "core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string toml = input;
  std::vector<std::string> overrides;
  if (const auto sep = input.find("\n---\n"); sep != std::string::npos) {
    toml = input.substr(0, sep);
    std::size_t at = sep + 5;
    while (at < input.size()) {
      const auto nl = input.find('\n', at);
      overrides.push_back(input.substr(at, nl == std::string::npos ? std::string::npos : nl - at));
      if (nl == std::string::npos) break;
      at = nl + 1;
    }
  }
  try {
    const celldry::Params p = celldry::parse_params(toml, "fuzz.toml", overrides);
    // what was accepted must satisfy the declared bounds
    for (const auto& s : celldry::parameter_table()) {
      if (s.kind != celldry::ParamSpec::Kind::Real) continue;
      const double v = s.get_real(p);
      if (!(v >= s.min && v <= s.max)) std::abort();
    }
  } catch (const celldry::InputError& e) {
    if (std::string(e.what()).empty()) std::abort();  // every refusal says why
  }
  return 0;
}
