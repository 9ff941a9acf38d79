#include "test_util.h"

#include "core/error.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>

namespace btf::test {

std::filesystem::path tempDir(const std::string& name) {
    // ctest runs every test as its own process, two at a time: folders are per test, so one
    // test's clean start never removes another's files.
    std::string owner = "no-test";
    if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info())
        owner = std::string(info->test_suite_name()) + "." + info->name();
    const auto dir = std::filesystem::path(BTF_TEST_TMP) / owner / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

std::filesystem::path sourcePath(const std::string& relative) {
    return std::filesystem::path(BTF_SOURCE_DIR) / relative;
}

std::filesystem::path binPath(const std::string& name) {
    return std::filesystem::path(BTF_BIN_DIR) / name;
}

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

std::string readFile(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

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
