// Errors: one exception type whose message is the single line a command prints on failure.
#pragma once

#include <stdexcept>
#include <string>

namespace btf {

// Thrown for bad input (a broken image, a wrong key, a truncated package) and for failed
// library calls. what() is one line naming the file, key or call at fault.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace btf
