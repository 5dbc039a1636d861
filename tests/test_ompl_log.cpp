// The OMPL benchmark log (experiment/ompl_log.hpp) read back by a parser of the grammar in OMPL's
// doc/markdown/benchmark.md ("The benchmark logfile format", EBNF), written here from the
// grammar, not from the writer: every production in order, the counts it announces (planners,
// properties, runs) matched by what follows, every measurement a num, inf, nan or empty.
#include <gtest/gtest.h>

#include <limits>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "uavplan/experiment/ompl_log.hpp"
#include "uavplan/model/problem.hpp"

namespace {

using namespace uavplan;

const std::regex kInt("-?[0-9]+");
const std::regex kFloat("-?([0-9]+\\.?[0-9]*([eE][-+]?[0-9]+)?|inf)");
const std::regex kNoSpace("[^ \\t]+");

struct Lines {
  std::vector<std::string> v;
  std::size_t at = 0;
  std::string next() {
    if (at >= v.size()) throw std::runtime_error("log ends early");
    return v[at++];
  }
};

// `<int><suffix>`: the int.
long counted(Lines& in, const std::string& suffix) {
  const std::string l = in.next();
  std::smatch m;
  if (!std::regex_match(l, m, std::regex("(-?[0-9]+)" + suffix))) {
    throw std::runtime_error("expected '<int>" + suffix + "', got '" + l + "'");
  }
  return std::stol(m[1]);
}

void expect_line(Lines& in, const std::regex& re, const std::string& what) {
  const std::string l = in.next();
  if (!std::regex_match(l, re)) throw std::runtime_error("expected " + what + ", got '" + l + "'");
}

void multi_line_string(Lines& in) {
  if (in.next() != "<<<|") throw std::runtime_error("expected <<<|");
  int strings = 0;
  while (in.next() != "|>>>") ++strings;
  if (strings == 0) throw std::runtime_error("empty multi_line_string");
}

void preamble(Lines& in) {
  expect_line(in, std::regex("[^ ]+ version [^ ]+"), "version");
  expect_line(in, std::regex("Experiment [^ \\t]+"), "experiment");
  if (in.v[in.at].find(" experiment properties") != std::string::npos) {
    const long n = counted(in, " experiment properties");
    for (long i = 0; i < n; ++i)
      expect_line(in, std::regex(".+ (BOOLEAN|INTEGER|REAL)=.+"), "exp_property");
  }
  expect_line(in, std::regex("Running on [^ \\t]+"), "hostname");
  expect_line(in, std::regex("Starting at [^ \\t]+"), "date");
  multi_line_string(in);                             // setup
  if (in.v[in.at] == "<<<|") multi_line_string(in);  // cpuinfo
  counted(in, " is the random seed");
  expect_line(in, std::regex("-?([0-9.eE+-]+|inf) seconds per run"), "time_limit");
  expect_line(in, std::regex("-?([0-9.eE+-]+|inf) MB per run"), "memory_limit");
  if (in.v[in.at].find(" runs per planner") != std::string::npos) counted(in, " runs per planner");
  expect_line(in, std::regex("[0-9.eE+-]+ seconds spent to collect the data"), "total_time");
}

void run_measurement(const std::string& line, long properties) {
  // data "; " repeated: `properties` fields, each followed by "; ".
  long fields = 0;
  std::size_t pos = 0;
  while (pos < line.size()) {
    const std::size_t end = line.find("; ", pos);
    if (end == std::string::npos) throw std::runtime_error("field without '; ' in '" + line + "'");
    const std::string data = line.substr(pos, end - pos);
    if (!data.empty() && data != "nan" && !std::regex_match(data, kFloat)) {
      throw std::runtime_error("data '" + data + "' is not num, inf, nan or empty");
    }
    ++fields;
    pos = end + 2;
  }
  if (fields != properties) {
    throw std::runtime_error(std::to_string(fields) + " fields, " + std::to_string(properties) +
                             " properties");
  }
}

// Parses the whole log; returns the planner names.
std::vector<std::string> parse(const std::string& text) {
  Lines in;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);) in.v.push_back(l);
  preamble(in);
  const long planners = counted(in, " planners");
  std::vector<std::string> names;
  for (long p = 0; p < planners; ++p) {
    const std::string name = in.next();
    if (!std::regex_match(name, kNoSpace)) throw std::runtime_error("planner name '" + name + "'");
    names.push_back(name);
    const long common = counted(in, " common properties");
    for (long i = 0; i < common; ++i) expect_line(in, std::regex(".+ = .*"), "planner_property");
    const long props = counted(in, " properties for each run");
    for (long i = 0; i < props; ++i)
      expect_line(in, std::regex(".+ (BOOLEAN|INTEGER|REAL)"), "property");
    const long runs = counted(in, " runs");
    for (long i = 0; i < runs; ++i) run_measurement(in.next(), props);
    if (in.next() != ".") throw std::runtime_error("planner data not closed by '.'");
  }
  if (in.at != in.v.size()) throw std::runtime_error("text after the last planner");
  return names;
}

TEST(OmplLog, ParsesByTheGrammarWithEveryRunOfEveryGroup) {
  Scenario s = Scenario::paper();
  s.lattice.n = 10;
  const auto p = std::make_shared<const Problem>(Problem::build(s));
  PlanRunner runner;
  std::vector<RunRecord> records;
  for (int run = 0; run < 3; ++run) {
    for (const char* algo : {"dp", "ga"}) {
      RunRecord r = runner.run(
          {p, "n=10", {algo, nlohmann::json::object(), std::string(algo) + " default"}, run},
          1 + run);
      r.experiment = "demo";
      records.push_back(r);
    }
  }
  RunRecord other = records.front();
  other.experiment = "another";  // not in the demo log
  records.push_back(other);
  OmplLogHeader h;
  h.experiment = "demo";
  h.host = "test host";
  h.date = "2026-12-17T00:00:00Z";
  h.setup = {"paper preset, n = 10"};
  h.seed = 1;
  h.time_limit_s = std::numeric_limits<double>::infinity();
  h.memory_limit_mb = 1024;
  h.total_s = 1.5;
  const std::string log = ompl_benchmark_log(h, records);
  std::vector<std::string> names;
  ASSERT_NO_THROW(names = parse(log)) << log;
  EXPECT_EQ(names, (std::vector<std::string>{"dp_default_[n=10]", "ga_default_[n=10]"}));
  EXPECT_NE(log.find("Running on test_host\n"), std::string::npos);
  EXPECT_NE(log.find("\n3 runs\n"), std::string::npos) << log;
}

TEST(OmplLog, TheParserRejectsWhatTheGrammarDoes) {
  const std::string good =
      "x version 1\nExperiment e\nRunning on h\nStarting at d\n<<<|\ns\n|>>>\n1 is the random "
      "seed\n1 seconds per run\n1 MB per run\n1 seconds spent to collect the data\n1 planners\n"
      "p\n0 common properties\n1 properties for each run\ntime REAL\n1 runs\n0.5; \n.\n";
  EXPECT_NO_THROW(parse(good));
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"1 runs\n0.5; ", "2 runs\n0.5; "},  // fewer runs than announced
           {"0.5; ", "0.5"},                    // missing separator
           {"0.5; ", "half; "},                 // not a number
           {"\np\n", "\np q\n"},                // whitespace in a planner name
           {"time REAL", "time TEXT"},          // unknown property type
           {"\n.\n", "\n"}}) {                  // planner data not closed
    std::string bad = good;
    bad.replace(bad.find(from), from.size(), to);
    EXPECT_ANY_THROW(parse(bad)) << bad;
  }
}

}  // namespace
