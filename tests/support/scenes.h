#pragma once
// The built-in suite's scene files, for the tests that go over all of them.
#include <algorithm>
#include <filesystem>
#include <vector>

namespace shadecheck::test {

/// Every *.json directly in `dir` (not the atlas' subfolder), sorted.
inline std::vector<std::filesystem::path> scene_files_in(const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace shadecheck::test
