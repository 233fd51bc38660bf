// What the end-to-end tests share: run the real `droplet` executable (DROPLET_BINARY) with its
// stdout and stderr captured, each test in a fresh folder of its own under the system temp
// folder, removed when the test passes and kept (for a look at the files) when it fails.
#pragma once

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace droplet::cli_test {

namespace fs = std::filesystem;

inline const fs::path kSource = DROPLET_SOURCE_DIR;
inline const fs::path kBinary = DROPLET_BINARY;

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

// Single-quoted for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q.append("'\\''");
    } else {
      q.push_back(c);
    }
  }
  q.push_back('\'');
  return q;
}

struct Result {
  int exit_code = -1;  // -1: did not exit normally (killed by a signal, e.g. a crash)
  std::string out, err;
  std::string command;
};

inline std::ostream& operator<<(std::ostream& os, const Result& r) {
  return os << "command: " << r.command << "\nexit code: " << r.exit_code << "\n--- stdout ---\n"
            << r.out << "--- stderr ---\n"
            << r.err;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // OpenMP threads that busy-wait at every barrier slow a run down many times over when the
    // cores are shared (ctest -j2 runs two of these at once on two cores); sleeping waits cost
    // nothing here. An explicit setting in the environment wins.
    setenv("OMP_WAIT_POLICY", "passive", 0);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("droplet-test-" + std::string(info->test_suite_name()) +
                                        "." + info->name() + "-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (HasFailure()) {
      std::cerr << "kept the files of this test in " << dir_ << "\n";
    } else {
      fs::remove_all(dir_);
    }
  }

  // Runs `droplet args...` with stdout and stderr captured to files in dir_.
  Result droplet(const std::vector<std::string>& args) {
    Result r;
    const int n = calls_++;
    const fs::path out = dir_ / ("stdout-" + std::to_string(n) + ".txt");
    const fs::path err = dir_ / ("stderr-" + std::to_string(n) + ".txt");
    r.command = shell_quote(kBinary.string());
    for (const std::string& a : args) {
      r.command += ' ';
      r.command += shell_quote(a);
    }
    const int status = std::system(
        (r.command + " >" + shell_quote(out.string()) + " 2>" + shell_quote(err.string())).c_str());
    if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    r.out = read_text(out);
    r.err = read_text(err);
    return r;
  }

  fs::path dir_;
  int calls_ = 0;
};

}  // namespace droplet::cli_test
