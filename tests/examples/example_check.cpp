// example_check - runs etopt_sim on one example config and checks its summary.json against
// the KKT optimum (ctest, tests/examples/CMakeLists.txt).
//
//   example_check --summary DIR/summary.json [checks...] -- ETOPT_SIM CONFIG --out DIR ...
//
// checks (each optional):
//   --expect-exit N         etopt_sim's exit status (default 0); with N != 0 the summary must say
//                           "failed" and carry that exit_code
//   --expect-stderr TEXT    stderr contains TEXT (repeatable)
//   --expect-warning TEXT   one of summary.json's warnings contains TEXT (repeatable)
//   --max-y V, --max-x V    max_abs_y_error / max_abs_x_error <= V
//   --scenario-max V,V,...  one bound per change instant on scenario_errors[k].max_abs_x_error
//                           (and their count must match)
//   --optimum id=v,...      summary optimum[id] == v (to 1e-9 relative)
//   --optimum-csv FILE COL  the same for every row of FILE (first column = id) against column
//                           COL (by header name); an empty cell = disconnected (optimum null)
//   --broadcasts-total N    broadcasts_total == N
//   --equal-broadcasts      every agent and constraint broadcast the same number of times
//   --min-sync N            events.csv next to the summary has at least N "sync" broadcasts
//                           (N = 0: exactly none)
// Exit 0 when every check passes, 1 otherwise (each failure is printed).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

int failures = 0;

void fail(const std::string& what) {
  std::cout << "FAIL: " << what << "\n";
  ++failures;
}

void pass(const std::string& what) {
  std::cout << "ok:   " << what << "\n";
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep))
    out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

/// Runs argv with stderr captured to a file; returns the exit status (-1 if it did not exit).
int run(const std::vector<std::string>& args, const fs::path& err_file) {
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string err = err_file.string();
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

bool close_to(double a, double b) {
  return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b));
}

void check_optimum(const Json& opt, const std::string& id, const std::string& cell) {
  if (!opt.contains(id)) return fail("optimum has no " + id);
  if (cell.empty()) {
    if (!opt[id].is_null()) fail("optimum[" + id + "] should be null (disconnected)");
    return;
  }
  const double want = std::stod(cell);
  if (!opt[id].is_number() || !close_to(opt[id].get<double>(), want))
    fail("optimum[" + id + "] = " + opt[id].dump() + ", expected " + cell);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> a(argv + 1, argv + argc), cmd;
  fs::path summary_path;
  int expect_exit = 0;
  std::vector<std::string> expect_stderr, expect_warning;
  double max_y = NAN, max_x = NAN;
  std::vector<double> scenario_max;
  bool has_scenario = false, equal_broadcasts = false;
  std::string optimum_list, csv_file, csv_col;
  long broadcasts_total = -1, min_sync = -1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string& k = a[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= a.size()) {
        std::cerr << "example_check: " << k << " needs a value\n";
        std::exit(2);
      }
      return a[++i];
    };
    if (k == "--") {
      cmd.assign(a.begin() + static_cast<long>(i) + 1, a.end());
      break;
    } else if (k == "--summary") {
      summary_path = next();
    } else if (k == "--expect-exit") {
      expect_exit = std::stoi(next());
    } else if (k == "--expect-stderr") {
      expect_stderr.push_back(next());
    } else if (k == "--expect-warning") {
      expect_warning.push_back(next());
    } else if (k == "--max-y") {
      max_y = std::stod(next());
    } else if (k == "--max-x") {
      max_x = std::stod(next());
    } else if (k == "--scenario-max") {
      has_scenario = true;
      for (const auto& v : split(next(), ','))
        scenario_max.push_back(std::stod(v));
    } else if (k == "--optimum") {
      optimum_list = next();
    } else if (k == "--optimum-csv") {
      csv_file = next();
      csv_col = next();
    } else if (k == "--broadcasts-total") {
      broadcasts_total = std::stol(next());
    } else if (k == "--equal-broadcasts") {
      equal_broadcasts = true;
    } else if (k == "--min-sync") {
      min_sync = std::stol(next());
    } else {
      std::cerr << "example_check: unknown option " << k << "\n";
      return 2;
    }
  }
  if (cmd.empty() || summary_path.empty()) {
    std::cerr << "usage: example_check --summary FILE [checks] -- ETOPT_SIM ARGS...\n";
    return 2;
  }
  fs::create_directories(summary_path.parent_path());
  const fs::path err_file = summary_path.parent_path().parent_path() /
                            (summary_path.parent_path().filename().string() + ".stderr.txt");
  std::cout << "running:";
  for (const auto& c : cmd)
    std::cout << " " << c;
  std::cout << "\n";
  const int code = run(cmd, err_file);
  const std::string err = read_file(err_file);
  if (code != expect_exit)
    fail("exit status " + std::to_string(code) + ", expected " + std::to_string(expect_exit) +
         "; stderr:\n" + err);
  else
    pass("exit status " + std::to_string(code));
  for (const auto& text : expect_stderr) {
    if (err.find(text) == std::string::npos)
      fail("stderr lacks \"" + text + "\":\n" + err);
    else
      pass("stderr has \"" + text + "\"");
  }
  Json s;
  try {
    s = Json::parse(read_file(summary_path));
  } catch (const std::exception& e) {
    fail(summary_path.string() + ": " + e.what());
    return 1;
  }
  for (const auto& text : expect_warning) {
    bool found = false;
    for (const auto& w : s.value("warnings", Json::array()))
      found = found || (w.is_string() && w.get<std::string>().find(text) != std::string::npos);
    if (!found)
      fail("no warning contains \"" + text + "\": " + s.value("warnings", Json::array()).dump());
    else
      pass("a warning contains \"" + text + "\"");
  }
  if (expect_exit != 0) {
    if (s.value("status", "") != "failed")
      fail("summary status " + s.value("status", "?") + ", expected failed");
    else if (s.value("exit_code", -1) != expect_exit)
      fail("summary exit_code " + s["exit_code"].dump());
    else
      pass("summary says failed: " + s.value("reason", ""));
    return failures ? 1 : 0;
  }
  if (s.value("status", "") != "ok") fail("summary status " + s.value("status", "?"));
  auto bound = [&](const char* key, double limit) {
    if (std::isnan(limit)) return;
    const double v = s.at(key).get<double>();
    if (!(v <= limit))
      fail(std::string(key) + " = " + fmt(v) + " > " + fmt(limit));
    else
      pass(std::string(key) + " = " + fmt(v) + " <= " + fmt(limit));
  };
  bound("max_abs_y_error", max_y);
  bound("max_abs_x_error", max_x);
  if (has_scenario) {
    const Json& se = s.at("scenario_errors");
    if (se.size() != scenario_max.size()) {
      fail("scenario_errors has " + std::to_string(se.size()) + " entries, expected " +
           std::to_string(scenario_max.size()));
    } else {
      for (std::size_t k = 0; k < se.size(); ++k) {
        const double v = se[k].at("max_abs_x_error").get<double>();
        const std::string what = "scenario_errors[" + std::to_string(k) +
                                 "] (t = " + fmt(se[k].at("at").get<double>()) +
                                 ") max_abs_x_error = " + fmt(v);
        if (!(v <= scenario_max[k]))
          fail(what + " > " + fmt(scenario_max[k]));
        else
          pass(what + " <= " + fmt(scenario_max[k]));
      }
    }
  }
  const Json& opt = s.at("optimum");
  if (!optimum_list.empty()) {
    for (const auto& item : split(optimum_list, ',')) {
      const auto eq = item.find('=');
      check_optimum(opt, item.substr(0, eq), item.substr(eq + 1));
    }
    pass("optimum matches " + optimum_list);
  }
  if (!csv_file.empty()) {
    std::istringstream in(read_file(csv_file));
    std::string line;
    std::getline(in, line);
    const auto header = split(line, ',');
    std::size_t col = 0;
    while (col < header.size() && header[col] != csv_col)
      ++col;
    if (col == header.size()) {
      fail(csv_file + " has no column " + csv_col);
    } else {
      int rows = 0;
      const int before = failures;
      while (std::getline(in, line)) {
        if (line.empty()) continue;
        const auto cells = split(line, ',');
        check_optimum(opt, cells.at(0), col < cells.size() ? cells[col] : "");
        ++rows;
      }
      if (rows != static_cast<int>(opt.size()))
        fail(csv_file + ": " + std::to_string(rows) + " rows, the optimum has " +
             std::to_string(opt.size()) + " agents");
      if (failures == before)
        pass("optimum matches " + csv_file + " column " + csv_col + " (" + std::to_string(rows) +
             " agents, independent numpy KKT solve)");
    }
  }
  if (broadcasts_total >= 0) {
    const long v = s.at("broadcasts_total").get<long>();
    if (v != broadcasts_total)
      fail("broadcasts_total = " + std::to_string(v) + ", expected " +
           std::to_string(broadcasts_total));
    else
      pass("broadcasts_total = " + std::to_string(v));
  }
  if (equal_broadcasts) {
    long first = -1;
    bool same = true;
    for (const auto& [id, n] : s.at("broadcasts").items()) {
      if (first < 0) first = n.get<long>();
      same = same && n.get<long>() == first;
    }
    if (!same)
      fail("broadcast counts differ: " + s.at("broadcasts").dump());
    else
      pass("every agent and constraint broadcast " + std::to_string(first) + " times");
  }
  if (min_sync >= 0) {
    std::istringstream in(read_file(summary_path.parent_path() / "events.csv"));
    std::string line;
    long sync = 0;
    while (std::getline(in, line))
      if (line.find(",sync,") != std::string::npos) ++sync;
    const bool ok = min_sync == 0 ? sync == 0 : sync >= min_sync;
    const std::string what = std::to_string(sync) + " sync broadcasts" +
                             (min_sync == 0 ? std::string(", expected none")
                                            : ", expected >= " + std::to_string(min_sync));
    if (!ok)
      fail(what);
    else
      pass(what);
  }
  std::cout << (failures ? "FAILED" : "PASSED") << "\n";
  return failures ? 1 : 0;
}
