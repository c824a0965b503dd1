#pragma once
// A file's bytes, whole, for tests that compare what was written.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace windfx::test {

inline std::string fileContents(const std::filesystem::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace windfx::test
