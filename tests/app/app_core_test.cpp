// In-process tests of etopt_sim_core (the simulator without its command line): the size
// limits and the output estimate, the in-memory input path of the fuzz target, and the run's
// stop conditions (interrupt flag, budgets) without spawning a process.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "config.hpp"
#include "expression.hpp"
#include "limits.hpp"
#include "output.hpp"
#include "simulate.hpp"

namespace {

namespace fs = std::filesystem;
using etopt_sim::LimitError;

const fs::path source_dir = ETOPT_APP_TEST_DIR;
const std::string ex1 = (source_dir / "ex1" / "config.yaml").string();

etopt_sim::Spec load(const std::string& path, etopt_sim::LoadOptions options = {},
                     const std::string& out = "") {
  std::vector<etopt_sim::Override> overrides;
  return etopt_sim::load_config(path, overrides, out, options);
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("etopt_core_test." + name);
  fs::remove_all(p);
  return p;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Limits, AgentCountAboveTheLimitNamesTheMemoryAndForce) {
  etopt_sim::LoadOptions o;
  o.limits.max_agents = 3;
  try {
    load(ex1, o);
    FAIL() << "expected a LimitError";
  } catch (const LimitError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("network.agents: 4 agents, above the limit of 3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("of memory"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--force"), std::string::npos) << msg;
  }
  o.limits = etopt_sim::Limits::none();
  EXPECT_EQ(load(ex1, o).n(), 4);
}

TEST(Limits, TenMillionAgentsGiveAnEstimateFarAboveTheLimit) {
  const etopt_sim::Spec spec = load(ex1);
  etopt_sim::OutputShape sh;
  sh.n = sh.traced = 1e7;
  sh.m = 1;
  sh.t_end = 20;
  sh.output_dt = 0.01;
  sh.threshold_rate = 1e7 / 0.1;
  const auto e = etopt_sim::estimate_outputs(sh);
  EXPECT_EQ(e.samples, 2001);
  EXPECT_EQ(e.trace_rows, 2.001e10);
  EXPECT_GT(e.bytes, 1e12);
  try {
    etopt_sim::check_output_size(spec, e, {});
    FAIL() << "expected a LimitError";
  } catch (const LimitError& ex) {
    const std::string msg = ex.what();
    EXPECT_NE(msg.find("1e+07 agents x 2001 samples"), std::string::npos) << msg;
    EXPECT_NE(msg.find("TB, above the limit of 2 GB"), std::string::npos) << msg;
  }
}

TEST(Limits, TheMessageNamesWhatMakesTheOutputLarge) {
  // With a tiny limit: which part of the estimate dominates decides what the error names.
  auto message = [](const std::vector<std::string>& sets) {
    std::vector<etopt_sim::Override> overrides;
    for (const auto& s : sets)
      overrides.push_back(etopt_sim::parse_override(s));
    etopt_sim::Spec spec = etopt_sim::load_config(ex1, overrides, "", {});
    spec.limits.max_output_bytes = 100;
    const std::vector<double> gamma(8, 0.01);  // what a threshold rule would have in force
    try {
      etopt_sim::check_output_size(spec, etopt_sim::estimate_outputs(spec, gamma), gamma);
    } catch (const LimitError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string scenario = "scenario=[";
  for (int k = 1; k <= 30; ++k)
    scenario += std::string(k > 1 ? ", " : "") + "{at: " + std::to_string(k * 0.05) +
                ", rhs: {constraint: agent1, scale: 1}}";
  scenario += "]";
  // The absolute rule's events are not estimated: thirty change instants are most of them.
  const std::string changes =
      message({"simulation.trigger.rule=absolute", "simulation.trigger.threshold=0.1",
               "simulation.output_dt=20", scenario});
  EXPECT_NE(changes.find("broadcasts at t = 0 and at each of the 30 timed change(s)"),
            std::string::npos)
      << changes;
  EXPECT_EQ(changes.find("gamma"), std::string::npos) << changes;
  // The same rule without changes: the traces are most of it, t_end and output_dt are named.
  const std::string traces =
      message({"simulation.trigger.rule=absolute", "simulation.trigger.threshold=0.1"});
  EXPECT_NE(traces.find("simulation.t_end = "), std::string::npos) << traces;
  EXPECT_EQ(traces.find("gamma"), std::string::npos) << traces;
  // Decentralized with a coarse output_dt: t_end / gamma broadcasts, gamma is named.
  const std::string rate = message({"simulation.output_dt=20"});
  EXPECT_NE(rate.find("simulation.trigger.gamma = 0.01"), std::string::npos) << rate;
}

TEST(Limits, EstimateIsCloseToTheRealOutput) {
  const fs::path out = scratch("estimate");
  const etopt_sim::Spec spec = load(ex1, {}, out.string());
  etopt_sim::RunOptions ro;
  ro.quiet = true;
  etopt_sim::run(spec, ro);
  double real = 0;
  for (const char* f : {"traces.csv", "multipliers.csv", "events.csv"})
    real += static_cast<double>(fs::file_size(out / f));
  // The events of uniform gamma are exact; gamma comes from the run's summary.
  const std::string summary = read(out / "summary.json");
  const auto at = summary.find("\"gamma\": {");
  ASSERT_NE(at, std::string::npos);
  const double gamma =
      std::stod(summary.substr(summary.find(':', summary.find("\"x11\"", at)) + 1));
  const auto e = etopt_sim::estimate_outputs(
      spec, std::vector<double>(static_cast<std::size_t>(spec.n() + spec.m()), gamma));
  EXPECT_GT(e.bytes, 0.5 * real);
  EXPECT_LT(e.bytes, 2.0 * real);
  fs::remove_all(out);
}

TEST(InMemory, DocumentsServedByTheLoaderCallback) {
  etopt_sim::LoadOptions o;
  o.read_file = [](const std::string& path, const etopt_sim::Loc*) {
    if (path == "mem/config.yaml")
      return etopt_sim::parse_yaml_document(
          "network: network.yaml\nproblem: {costs: {a: {a: 1}, b: {a: 2}}, constraints: [{name: s, "
          "terms: {a: 1, b: 1}, rhs: 1}]}\nsimulation: {t_end: 1, physical: false}\n",
          path);
    return etopt_sim::parse_yaml_document("agents: [{id: a}, {id: b}]\nedges: [[a, b]]\n", path);
  };
  const etopt_sim::Spec spec = load("mem/config.yaml", o);
  EXPECT_EQ(spec.n(), 2);
  EXPECT_EQ(spec.m(), 1);
  std::ostringstream report;
  etopt_sim::validate(spec, report);
  EXPECT_NE(report.str().find("n = 2 agents"), std::string::npos) << report.str();
}

// Long mappings (per-agent ones hold every agent) find a repeated key through an index
// instead of a scan: the same error, at the repeat, naming the first.
TEST(LongMapping, DuplicateKeyIsFoundWhereverItIs) {
  for (const int count : {3, 16, 17, 40}) {
    for (const int repeat_of : {0, count / 2, count - 1}) {
      std::string text = "{";
      for (int k = 0; k < count; ++k)
        text += "k" + std::to_string(k) + ": " + std::to_string(k) + ", ";
      text += "k" + std::to_string(repeat_of) + ": 99, later: 1}";
      try {
        etopt_sim::parse_yaml_document(text, "m.yaml");
        ADD_FAILURE() << "no error for " << text;
      } catch (const etopt_sim::InputError& e) {
        const std::string msg = e.what();
        const std::string key = "k" + std::to_string(repeat_of);
        EXPECT_NE(msg.find("duplicate key '" + key + "'"), std::string::npos) << msg;
        // The first occurrence's column: "{" then "kJ: J, " for every earlier key.
        std::size_t column = 2;
        for (int k = 0; k < repeat_of; ++k)
          column += ("k" + std::to_string(k) + ": " + std::to_string(k) + ", ").size();
        EXPECT_NE(msg.find("(first given at m.yaml:1:" + std::to_string(column) + ")"),
                  std::string::npos)
            << msg;
      }
    }
    // Without the repeat: every key kept, in file order.
    std::string text = "{";
    for (int k = 0; k < count; ++k)
      text += "k" + std::to_string(k) + ": " + std::to_string(k) + (k + 1 < count ? ", " : "}");
    const etopt_sim::Node n = etopt_sim::parse_yaml_document(text, "m.yaml");
    ASSERT_EQ(n.map.size(), static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k)
      EXPECT_EQ(n.map[static_cast<std::size_t>(k)].key, "k" + std::to_string(k));
  }
}

TEST(LongMapping, PerAgentGammaByNameOverManyAgents) {
  // 40 agents on a path, 39 rows; gamma given for every agent and row by name, one wrong name.
  constexpr int n = 40;
  auto documents = [](bool wrong_name) {
    std::string costs, rows, agents, edges, gamma;
    for (int i = 0; i < n; ++i) {
      const std::string id = "a" + std::to_string(i);
      costs += id + ": {a: 1}, ";
      agents += "{id: " + id + "}, ";
      gamma += id + ": " + std::to_string(0.001 * (i + 1)) + ", ";
      if (i + 1 < n) {
        const std::string next = "a" + std::to_string(i + 1), row = "r" + std::to_string(i);
        rows += "{name: " + row + ", terms: {" + id + ": 1, " + next + ": 1}, rhs: 1}, ";
        edges += "[" + id + ", " + next + "], ";
        gamma += (wrong_name && i == 20 ? std::string("r20x") : row) + ": " +
                 std::to_string(0.0005 * (i + 1)) + ", ";
      }
    }
    return std::make_pair(
        "network: network.yaml\nproblem: {costs: {" + costs + "}, constraints: [" + rows +
            "]}\nsimulation: {t_end: 1, physical: false, trigger: {gamma: {" + gamma + "}}}\n",
        "agents: [" + agents + "]\nedges: [" + edges + "]\n");
  };
  for (const bool wrong : {false, true}) {
    const auto docs = documents(wrong);
    etopt_sim::LoadOptions o;
    o.read_file = [&docs](const std::string& path, const etopt_sim::Loc*) {
      return etopt_sim::parse_yaml_document(path == "mem/config.yaml" ? docs.first : docs.second,
                                            path);
    };
    if (wrong) {
      try {
        load("mem/config.yaml", o);
        ADD_FAILURE() << "no error for the name r20x";
      } catch (const etopt_sim::InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("'r20x' is neither an agent id nor a constraint name"),
                  std::string::npos)
            << msg;
        EXPECT_NE(msg.find("r20"), std::string::npos) << msg;
      }
      continue;
    }
    const etopt_sim::Spec spec = load("mem/config.yaml", o);
    ASSERT_EQ(spec.n(), n);
    ASSERT_EQ(spec.m(), n - 1);
    const auto& g = spec.sim.trigger.gamma.value;
    ASSERT_EQ(g.size(), static_cast<std::size_t>(2 * n - 1));
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(g[static_cast<std::size_t>(i)].has_value()) << i;
      EXPECT_DOUBLE_EQ(*g[static_cast<std::size_t>(i)], 0.001 * (i + 1)) << "agent " << i;
    }
    for (int l = 0; l + 1 < n; ++l) {
      ASSERT_TRUE(g[static_cast<std::size_t>(n + l)].has_value()) << l;
      EXPECT_DOUBLE_EQ(*g[static_cast<std::size_t>(n + l)], 0.0005 * (l + 1)) << "row " << l;
    }
  }
}

// Expression::affine_in_x: the (c0, c1) that the run uses instead of muparser for linear
// terms, against coefficients computed here in C++ from the same literals.
TEST(Affine, CoefficientsOfLinearTextsAndNoneForOthers) {
  using etopt_sim::Expression;
  const etopt_sim::Params params = {{"k", 0.25}, {"c", -3.0}};
  etopt_sim::Loc where;
  where.source = std::make_shared<const std::string>("affine test");
  auto affine = [&](const std::string& text) {
    return Expression::compile(text, Expression::x | Expression::t, params, where, "test")
        .affine_in_x();
  };
  struct Case {
    const char* text;
    double c0, c1;
  };
  const Case exact[] = {
      {"-3.5964075448683221*x", 0.0, -3.5964075448683221},
      {"+2*x", 0.0, 2.0},
      {"x", 0.0, 1.0},
      {"-x", 0.0, -1.0},
      {"1.5e-3*x - 2", -2.0, 1.5e-3},
      {"x/4 + 0.5", 0.5, 0.25},
      {"2.*x + .5", 0.5, 2.0},
      {"3E+2*x", 0.0, 300.0},
      {"(1 + 2)*x", 0.0, 3.0},
      {"k*x + c", -3.0, 0.25},
      {"-(2*x - 1)", 1.0, -2.0},
      {"x^1 * 7", 0.0, 7.0},
      {"sin(1)*x", 0.0, std::sin(1.0)},
  };
  for (const auto& c : exact) {
    const auto f = affine(c.text);
    ASSERT_TRUE(f.has_value()) << c.text;
    EXPECT_EQ(f->first, c.c0) << c.text;
    EXPECT_EQ(f->second, c.c1) << c.text;
  }
  for (const char* text : {"x*x", "x^2", "sin(x)", "t*x", "x + t", "1/x", "abs(x)", "x > 0"})
    EXPECT_FALSE(affine(text).has_value()) << text;
  // Without its compiled form (dropped for affine plant terms) an expression still evaluates
  // (compiled again) and keeps its affine form; copies share both.
  const auto e = Expression::compile("k*x^2 + c", Expression::x, params, where, "test");
  const Expression copy = e;
  e.drop_compiled();
  EXPECT_EQ(copy(2.0, 0.0), 0.25 * 4.0 - 3.0);
  EXPECT_FALSE(copy.affine_in_x().has_value());
  const auto f = Expression::compile("2*x + 1", Expression::x, params, where, "test");
  ASSERT_TRUE(f.affine_in_x().has_value());
  f.drop_compiled();
  EXPECT_EQ(f.affine_in_x()->second, 2.0);
  EXPECT_EQ(f(3.0, 0.0), 7.0);
  EXPECT_THROW(f.run_value(std::nan(""), 0.0, 0.0, "a"), etopt_sim::ExpressionFailure);
}

TEST(Stop, InterruptFlagEndsTheRunAsInterrupted) {
  const fs::path out = scratch("interrupt");
  const etopt_sim::Spec spec = load(ex1, {}, out.string());
  volatile std::sig_atomic_t flag = SIGTERM;
  etopt_sim::RunOptions ro;
  ro.quiet = true;
  ro.interrupt = &flag;
  try {
    etopt_sim::run(spec, ro);
    FAIL() << "expected Interrupted";
  } catch (const etopt_sim::Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGTERM);
  }
  const std::string s = read(out / "summary.json");
  EXPECT_NE(s.find("\"status\": \"interrupted\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"signal\": \"SIGTERM\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"exit_code\": 143"), std::string::npos) << s;
  EXPECT_FALSE(fs::exists(out / "traces.csv"));
  fs::remove_all(out);
}

TEST(Stop, BudgetsEndTheRunAsInterrupted) {
  const fs::path out = scratch("budget");
  const etopt_sim::Spec spec = load(ex1, {}, out.string());
  etopt_sim::RunOptions ro;
  ro.quiet = true;
  ro.max_broadcasts = 100;
  try {
    etopt_sim::run(spec, ro);
    FAIL() << "expected Interrupted";
  } catch (const etopt_sim::Interrupted& e) {
    EXPECT_EQ(e.signal(), 0);
    EXPECT_GT(e.time(), 0.0);
  }
  std::size_t rows = 0;
  std::ifstream in(out / "events.csv.part");
  for (std::string l; std::getline(in, l);)
    ++rows;
  EXPECT_EQ(rows, 101u) << "the header and the 100 broadcasts of the budget";
  fs::remove_all(out);
}

}  // namespace

// The CSV writer buffers 64 KiB and writes rows out as it goes: rows that cross the buffer's
// end, a field longer than the whole buffer, and the words for non-finite numbers must come
// out byte for byte as written, each number reading back (strtod) to the same double.
TEST(CsvFile, RowsAcrossTheBufferAndAFieldLongerThanItReadBackExactly) {
  const fs::path dir = scratch("csv");
  fs::create_directories(dir);
  const std::string path = (dir / "t.csv").string();
  const std::string huge(200000, 'h');
  const int rows = 30000;
  auto value = [](int i) { return 1.0 / (i + 3) + i * 1e-7; };
  {
    etopt_sim::CsvFile f(path, "i,v,name");
    for (int i = 0; i < rows; ++i) {
      f.field(static_cast<double>(i))
          .field(value(i))
          .field(i == 777 ? huge : "a" + std::to_string(i));
      f.end_row();
    }
    f.field(std::nan("")).field(1.0 / 0.0).field(-1.0 / 0.0);
    f.end_row();
    f.start_sync();
    f.finish();
    f.publish();
  }
  std::istringstream in(read(path));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "i,v,name");
  for (int i = 0; i < rows; ++i) {
    ASSERT_TRUE(std::getline(in, line)) << "row " << i;
    const auto c1 = line.find(','), c2 = line.find(',', c1 + 1);
    ASSERT_NE(c2, std::string::npos) << line.substr(0, 80);
    EXPECT_EQ(std::strtod(line.substr(0, c1).c_str(), nullptr), static_cast<double>(i));
    EXPECT_EQ(std::strtod(line.substr(c1 + 1, c2 - c1 - 1).c_str(), nullptr), value(i)) << i;
    EXPECT_EQ(line.substr(c2 + 1), i == 777 ? huge : "a" + std::to_string(i));
  }
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "nan,inf,-inf");
  EXPECT_FALSE(std::getline(in, line));
  EXPECT_FALSE(fs::exists(path + ".part"));
  fs::remove_all(dir);
}

// The CSV writer (CsvWriter): the run hands over raw records in chunks of 1024, and the rows
// are formatted by a thread of its own (simulation.threads >= 2) or in place. Either way each
// file must hold its rows in order, each number reading back to the same double and each name
// the one of its index, for rows of the three files interleaved and a record count that is not
// a whole number of chunks.
TEST(CsvWriter, RowsInOrderOnTheThreadAndInPlace) {
  const fs::path dir = scratch("csv_writer");
  std::vector<std::string> names;
  for (int a = 0; a < 37; ++a)
    names.push_back(a % 5 == 0 ? "constraint_with_a_longer_name_" + std::to_string(a)
                               : "a" + std::to_string(a));
  const int rows = 7 * 1024 + 333;
  auto t_of = [](int i) { return i * 1e-3 + 1.0 / 3.0; };
  auto v_of = [](int i, int k) { return std::sin(i + 0.5 + k) * std::pow(10.0, k - 2); };
  const char* causes[] = {"init", "threshold", "sync"};
  auto name_of = [&](int i) { return names[static_cast<std::size_t>(i % 37)]; };
  std::string bytes[2][3];
  for (const bool threaded : {false, true}) {
    const fs::path out = dir / (threaded ? "threaded" : "in_place");
    fs::create_directories(out);
    {
      etopt_sim::CsvWriter w(out.string(), names, threaded);
      EXPECT_EQ(w.threaded(), threaded);
      for (int i = 0; i < rows; ++i) {
        const auto a = static_cast<std::size_t>(i % 37);
        if (i % 3 == 0)
          w.trace(t_of(i), a,
                  {v_of(i, 0), v_of(i, 1), v_of(i, 2), v_of(i, 3), v_of(i, 4), v_of(i, 5)});
        else if (i % 3 == 1)
          w.multiplier(t_of(i), a, v_of(i, 0), v_of(i, 1));
        else
          w.event(t_of(i), a, causes[i % 7 % 3], v_of(i, 0));
      }
      w.start_sync();
      w.finish();
      w.publish();
    }
    const char* files[] = {"traces.csv", "multipliers.csv", "events.csv"};
    const char* headers[] = {"t,agent,x,y,y_tilde,u,e_hat,ebar_hat", "t,constraint,mu,mu_tilde",
                             "t,agent,cause,value"};
    for (int f = 0; f < 3; ++f) {
      bytes[threaded][f] = read(out / files[f]);
      std::istringstream in(bytes[threaded][f]);
      std::string line;
      ASSERT_TRUE(std::getline(in, line));
      EXPECT_EQ(line, headers[f]);
      for (int i = f; i < rows; i += 3) {
        ASSERT_TRUE(std::getline(in, line)) << files[f] << " row " << i;
        std::vector<std::string> c;
        std::stringstream ss(line);
        for (std::string x; std::getline(ss, x, ',');)
          c.push_back(x);
        ASSERT_EQ(c.size(), f == 0 ? 8u : 4u) << line;
        EXPECT_EQ(std::strtod(c[0].c_str(), nullptr), t_of(i)) << line;
        EXPECT_EQ(c[1], name_of(i)) << line;
        if (f == 2) {
          EXPECT_EQ(c[2], causes[i % 7 % 3]) << line;
          EXPECT_EQ(std::strtod(c[3].c_str(), nullptr), v_of(i, 0)) << line;
        } else {
          for (std::size_t k = 2; k < c.size(); ++k)
            EXPECT_EQ(std::strtod(c[k].c_str(), nullptr), v_of(i, static_cast<int>(k) - 2)) << line;
        }
      }
      EXPECT_FALSE(std::getline(in, line)) << files[f];
      EXPECT_FALSE(fs::exists(out / (std::string(files[f]) + ".part")));
    }
  }
  for (int f = 0; f < 3; ++f)
    EXPECT_TRUE(bytes[0][f] == bytes[1][f]) << "the thread wrote other bytes than in place";
  fs::remove_all(dir);
}

// A run stopped by its broadcast budget with the event writer on a thread: the rows handed
// over until the stop are all in events.csv.part, none twice, even when the budget ends the
// run in the middle of a chunk after several were handed over.
TEST(Stop, BroadcastBudgetWithTheEventWriterOnAThread) {
  const fs::path out = scratch("budget_threads");
  etopt_sim::Spec spec = load(ex1, {}, out.string());
  spec.sim.threads = 2;
  spec.sim.t_end = 60.0;  // ~8 000 broadcasts: the budget stops the run in its third chunk
  etopt_sim::RunOptions ro;
  ro.quiet = true;
  ro.max_broadcasts = 5000;
  EXPECT_THROW(etopt_sim::run(spec, ro), etopt_sim::Interrupted);
  std::vector<std::string> rows;
  std::ifstream in(out / "events.csv.part");
  for (std::string l; std::getline(in, l);)
    rows.push_back(l);
  ASSERT_EQ(rows.size(), 5001u) << "the header and the 5000 broadcasts of the budget";
  EXPECT_EQ(rows[0], "t,agent,cause,value");
  double last = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double t = std::strtod(rows[k].c_str(), nullptr);
    EXPECT_GE(t, last) << "row " << k << " out of order: " << rows[k];
    last = t;
  }
  EXPECT_FALSE(fs::exists(out / "events.csv"));
  fs::remove_all(out);
}
