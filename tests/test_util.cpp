#include "test_util.h"

#include <array>
#include <cstdio>
#include <sys/wait.h>

namespace btf::test {

std::filesystem::path tempDir(const std::string& name) {
    const auto dir = std::filesystem::path(BTF_TEST_TMP) / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

std::filesystem::path sourcePath(const std::string& relative) {
    return std::filesystem::path(BTF_SOURCE_DIR) / relative;
}

std::filesystem::path binPath(const std::string& name) { return std::filesystem::path(BTF_BIN_DIR) / name; }

int runCommand(const std::string& command, std::string* output) {
    FILE* pipe = popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return -1;
    std::array<char, 4096> buffer;
    std::string text;
    while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) text.append(buffer.data(), n);
    const int status = pclose(pipe);
    if (output) *output = text;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace btf::test
