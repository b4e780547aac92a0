// A per-process scratch folder for the GIS tests, removed when the test binary exits.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace qs::test {

inline std::string tempPath(const std::string& name) {
    struct Folder {
        std::filesystem::path path =
            std::filesystem::temp_directory_path() / ("qs_gis_tests_" + std::to_string(::getpid()));
        Folder() { std::filesystem::create_directories(path); }
        ~Folder() {
            std::error_code ec;
            std::filesystem::remove_all(path, ec);
        }
    };
    static const Folder folder;
    return (folder.path / name).string();
}

}  // namespace qs::test
