// app_test_util.hpp - helpers of the end-to-end tests of etopt_sim (tests/app/*_test.cpp): run
// the built binary with its output in a scratch folder, read its files.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace app_test {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

inline const std::string sim = ETOPT_SIM_EXE;
inline const fs::path source_dir = ETOPT_APP_TEST_DIR;
inline const fs::path work_root = ETOPT_APP_WORK_DIR;
inline const std::string ex1 = (source_dir / "ex1" / "config.yaml").string();
/// The repository (source_dir is tests/app), for the examples' configs.
inline const std::string repo_root = source_dir.parent_path().parent_path().string();

struct Result {
  int code = -1;
  std::string out, err;
};

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A scratch folder for the current test (emptied).
inline fs::path scratch(const std::string& suffix = "") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name() + suffix;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_') c = '_';
  const fs::path p = work_root / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

/// Starts etopt_sim with stdout / stderr redirected to files in dir; returns the pid.
inline pid_t spawn(const std::vector<std::string>& args, const fs::path& dir) {
  std::vector<std::string> argv_s = {sim};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, sim.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  return pid;
}

inline Result run(const std::vector<std::string>& args, const fs::path& dir) {
  Result r;
  const pid_t pid = spawn(args, dir);
  if (pid < 0) return r;
  int status = 0;
  waitpid(pid, &status, 0);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_file(dir / "stdout.txt");
  r.err = read_file(dir / "stderr.txt");
  return r;
}

inline Json summary(const fs::path& out) {
  return Json::parse(read_file(out / "summary.json"));
}

inline std::vector<std::string> lines(const fs::path& p) {
  std::vector<std::string> v;
  std::ifstream in(p);
  for (std::string s; std::getline(in, s);)
    v.push_back(s);
  return v;
}

inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> v;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep))
    v.push_back(cur);
  if (!s.empty() && s.back() == sep) v.push_back("");
  return v;
}

}  // namespace app_test
