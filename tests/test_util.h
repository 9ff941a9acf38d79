// Helpers shared by the test suites.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace btf::test {

// A fresh, empty folder under the build tree, private to the running test (BTF_TEST_TMP /
// Suite.Test / name): removed at the start of the next run, kept afterwards for inspection.
std::filesystem::path tempDir(const std::string& name);

// Path of a file in the source tree (e.g. "scenes/plane.json").
std::filesystem::path sourcePath(const std::string& relative);

// Path of a built binary in build/bin.
std::filesystem::path binPath(const std::string& name);

// The message of the btf::Error that `f` throws, or "" when it returns normally (any other
// exception propagates, so the test fails on it).
std::string errorOf(const std::function<void()>& f);

// The whole file's bytes ("" when it cannot be read).
std::string readFile(const std::filesystem::path& file);

// Runs a shell command, returns its exit status; stdout+stderr captured into `output`.
int runCommand(const std::string& command, std::string* output = nullptr);

}  // namespace btf::test
