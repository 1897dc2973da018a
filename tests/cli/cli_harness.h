// Running the facerelight host from tests.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace facerelight::test {

struct RunResult {
    int status = -1;  // exit status (or 128 + signal)
    std::string out, err;
};

/// Runs the built host with `args`; `env` entries are added to the environment.
RunResult run_host(const std::vector<std::string>& args,
                   const std::map<std::string, std::string>& env = {});
/// Runs any program (argv[0] looked up in PATH).
RunResult run_program(const std::vector<std::string>& argv,
                      const std::map<std::string, std::string>& env = {});

/// Number of lines in s (a trailing newline does not start a new line).
int line_count(const std::string& s);
/// Files in a folder (names only, sorted).
std::vector<std::string> list_dir(const std::string& dir);
/// Byte-exact file content.
std::string file_bytes(const std::string& path);

}  // namespace facerelight::test
