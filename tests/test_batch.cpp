// Batch planning through the command line: a job's result file is `uavplan plan --out`'s for the
// same job (timings aside), a failed job is reported with its id and reason while the others
// complete, a resumed run plans only what is missing (also after the run was killed), and, when
// the MPI program is built, 1, 2 and 3 ranks write byte-identical files. The same for an
// experiment's runs shared among ranks (`uavplan-mpi experiment`, docs/experiments.md): the
// files of 1, 2 and 3 ranks are those of `uavplan experiment`, a failed run is named while the
// others' runs are kept, and a killed run resumes without planning its finished runs again.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_util.hpp"

namespace {

using nlohmann::json;
using uavplan_test::CliRun;
using uavplan_test::quote;
using uavplan_test::read_text;
using uavplan_test::run_cli;
using uavplan_test::TempDir;
using uavplan_test::write_text;
namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The test's own reading of "timings aside": every key ending in _seconds, at any depth.
void drop_seconds(json& j) {
  if (j.is_object()) {
    std::vector<std::string> keys;
    for (auto& [k, v] : j.items()) {
      if (k.size() > 8 && k.compare(k.size() - 8, 8, "_seconds") == 0) {
        keys.push_back(k);
      } else {
        drop_seconds(v);
      }
    }
    for (const std::string& k : keys) j.erase(k);
  } else if (j.is_array()) {
    for (json& v : j) drop_seconds(v);
  }
}

json read_json_file(const std::string& path) { return json::parse(read_text(path)); }

// A temporary a killed writer left behind (hidden: ".NAME.tmp-PID-N.json"), not an output.
bool hidden(const fs::path& p) { return p.filename().string().starts_with("."); }

// Every output file under dir (relative name -> bytes).
std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && !hidden(e.path())) {
      out[fs::relative(e.path(), dir).string()] = read_text(e.path());
    }
  }
  return out;
}

std::size_t result_files(const fs::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "jobs", ec)) {
    if (e.path().extension() == ".json" && !hidden(e.path())) ++n;
  }
  return n;
}

// Seconds, not milliseconds, per job: long enough to kill a run between two jobs.
std::string slow_jobs(int count) {
  std::string text;
  for (int i = 0; i < count; ++i) {
    text += json{{"id", "slow-" + std::to_string(i)},
                 {"algo", "ga"},
                 {"seed", i + 1},
                 {"options", {{"population", 400}, {"generations", 400}}}}
                .dump() +
            "\n";
  }
  return text;
}

class BatchCli : public ::testing::Test {
 protected:
  TempDir dir_{"batch"};
  std::string jobs(const std::string& text) {
    const std::string path = dir_.file("jobs.jsonl");
    write_text(path, text);
    return path;
  }
  // With MPI (below).
  void expect_mpi_resume_completes(const std::string& args, const fs::path& out, std::size_t total,
                                   std::size_t left);
};

TEST_F(BatchCli, EachJobIsWhatPlanWrites) {
  json inline_scenario = json::parse(run_cli(dir_, "scenario").out);
  inline_scenario["lattice"]["n"] = 9;
  const std::string list = jobs(
      "# three jobs\n"
      "{\"id\": \"astar-n10\", \"n\": 10}\n"
      "\n"
      "{\"id\": \"ga\", \"algo\": \"ga\", \"seed\": 7, \"n\": 8, \"options\": {\"population\": "
      "20}}\n" +
      json{{"id", "dpga-inline"},
           {"algo", "dpga"},
           {"seed", 3},
           {"options", {{"q", 2}}},
           {"scenario", inline_scenario}}
          .dump() +
      "\n");
  const CliRun r = run_cli(dir_, "batch " + quote(list) + " --out " + quote(dir_.file("out")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "3 jobs: 3 solved")) << r.out;
  write_text(dir_.file("inline.json"), inline_scenario.dump());
  const std::map<std::string, std::string> plan_args = {
      {"astar-n10", "--n 10"},
      {"ga", "--algo ga --seed 7 --n 8 --opt population=20"},
      {"dpga-inline", "--algo dpga --seed 3 --q 2 --scenario " + quote(dir_.file("inline.json"))}};
  for (const auto& [id, args] : plan_args) {
    const CliRun p = run_cli(
        dir_, "plan --quiet --threads 1 " + args + " --out " + quote(dir_.file(id + ".plan.json")));
    ASSERT_EQ(p.code, 0) << p.err;
    json planned = read_json_file(dir_.file(id + ".plan.json"));
    json batched = read_json_file(dir_.file("out/jobs/" + id + ".json"));
    EXPECT_TRUE(batched.contains("wall_seconds"));
    drop_seconds(planned);
    drop_seconds(batched);
    EXPECT_EQ(planned, batched) << id;
  }
  const json summary = read_json_file(dir_.file("out/summary.json"));
  ASSERT_EQ(summary["results"].size(), 3u);
  EXPECT_EQ(summary["results"][0]["id"], "astar-n10");
  EXPECT_EQ(summary["results"][2]["id"], "dpga-inline");
  EXPECT_EQ(summary["exit_code"], 0);
}

TEST_F(BatchCli, AFailedJobIsReportedAndTheOthersComplete) {
  const std::string list = jobs(
      "{\"id\": \"good-1\", \"n\": 6}\n"
      "{\"id\": \"missing\", \"scenario\": \"no-such-file.json\"}\n"
      "{\"id\": \"typo\", \"algo\": \"astra\"}\n"
      "this is not json\n"
      "{\"id\": \"good-2\", \"n\": 7, \"seeed\": 1}\n"
      "{\"id\": \"good-3\", \"n\": 7}\n");
  const CliRun r = run_cli(dir_, "batch " + quote(list) + " --out " + quote(dir_.file("out")));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "job missing failed: ")) << r.err;
  EXPECT_TRUE(contains(r.err, "no-such-file.json")) << r.err;
  EXPECT_TRUE(contains(r.err, "job typo failed: ")) << r.err;
  EXPECT_TRUE(contains(r.err, "astra")) << r.err;
  EXPECT_TRUE(contains(r.err, "job line-4 failed: ")) << r.err;
  EXPECT_TRUE(contains(r.err, "job good-2 failed: ")) << r.err;
  EXPECT_TRUE(contains(r.err, "seeed")) << r.err;
  const json summary = read_json_file(dir_.file("out/summary.json"));
  EXPECT_EQ(summary["jobs"], 6);
  EXPECT_EQ(summary["solved"], 2);
  EXPECT_EQ(summary["failed"], 4);
  EXPECT_EQ(summary["results"][5]["status"], "solved");
  EXPECT_EQ(summary["results"][1]["exit_code"], 2);
  EXPECT_TRUE(contains(summary["results"][1]["error"].get<std::string>(), "no-such-file"));
}

TEST_F(BatchCli, ResumePlansOnlyWhatIsMissing) {
  const std::string list = jobs(
      "{\"id\": \"a\", \"n\": 6}\n{\"id\": \"b\", \"n\": 7}\n"
      "{\"id\": \"c\", \"algo\": \"ga\", \"n\": 6}\n");
  const std::string out = dir_.file("out");
  const CliRun first = run_cli(dir_, "batch " + quote(list) + " --no-timings --out " + quote(out));
  ASSERT_EQ(first.code, 0) << first.err;
  EXPECT_TRUE(contains(first.out, "planned    3 now, 0 already done")) << first.out;
  const auto before = files_of(out);
  fs::remove(out + "/jobs/b.json");
  const CliRun second = run_cli(dir_, "batch " + quote(list) + " --no-timings --out " + quote(out));
  ASSERT_EQ(second.code, 0) << second.err;
  EXPECT_TRUE(contains(second.out, "planned    1 now, 2 already done")) << second.out;
  EXPECT_EQ(files_of(out), before);
  for (const auto& [name, text] : before) EXPECT_FALSE(contains(text, "_seconds")) << name;
}

TEST_F(BatchCli, AFolderOfScenariosIsAList) {
  const fs::path folder = dir_.path() / "scenarios";
  fs::create_directory(folder);
  json s = json::parse(run_cli(dir_, "scenario").out);
  s["lattice"]["n"] = 6;
  write_text((folder / "six.json").string(), s.dump());
  s["lattice"]["n"] = 5;
  write_text((folder / "five.json").string(), s.dump());
  write_text((folder / "notes.txt").string(), "not a job");
  const CliRun r =
      run_cli(dir_, "batch " + quote(folder.string()) + " --out " + quote(dir_.file("out")));
  ASSERT_EQ(r.code, 0) << r.err;
  const json summary = read_json_file(dir_.file("out/summary.json"));
  ASSERT_EQ(summary["results"].size(), 2u);
  EXPECT_EQ(summary["results"][0]["id"], "five");
  EXPECT_EQ(read_json_file(dir_.file("out/jobs/six.json"))["problem"]["n"], 6);
}

TEST_F(BatchCli, ABadListIsRefusedBeforeAnyJob) {
  const CliRun dup = run_cli(dir_, "batch " + quote(jobs("{\"id\": \"a\"}\n{\"id\": \"a\"}\n")) +
                                       " --out " + quote(dir_.file("out")));
  EXPECT_EQ(dup.code, 2);
  EXPECT_TRUE(contains(dup.err, "\"a\" is given twice")) << dup.err;
  const CliRun unsafe = run_cli(
      dir_, "batch " + quote(jobs("{\"id\": \"../x\"}\n")) + " --out " + quote(dir_.file("out")));
  EXPECT_EQ(unsafe.code, 2);
  EXPECT_TRUE(contains(unsafe.err, "id")) << unsafe.err;
  EXPECT_FALSE(fs::exists(dir_.file("x.json")));
  const CliRun missing =
      run_cli(dir_, "batch " + quote(dir_.file("nope.jsonl")) + " --out " + quote(dir_.file("o")));
  EXPECT_EQ(missing.code, 2);
  EXPECT_TRUE(contains(missing.err, "JOBS")) << missing.err;
}

// Starts argv in a process group of its own (so that a kill reaches everything it started).
pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    FILE* f = std::freopen(log.c_str(), "w", stdout);
    (void)f;
    dup2(1, 2);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// The processes whose parent is pid, and theirs (from /proc).
std::vector<pid_t> descendants(pid_t pid) {
  std::map<pid_t, std::vector<pid_t>> children;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = read_text((e.path() / "stat").string());
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t parent = 0;
    rest >> state >> parent;
    children[parent].push_back(std::stoi(name));
  }
  std::vector<pid_t> out, todo{pid};
  while (!todo.empty()) {
    const pid_t p = todo.back();
    todo.pop_back();
    for (pid_t c : children[p]) {
      out.push_back(c);
      todo.push_back(c);
    }
  }
  return out;
}

// Kills the run (the launcher and every process under it, as a power cut would) once `done`
// results are in; returns how many complete results it left.
std::size_t kill_after(pid_t pid, const fs::path& out, std::size_t done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (result_files(out) < done && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGSTOP);  // no new children while the tree is read
  for (pid_t p : descendants(pid)) kill(p, SIGKILL);
  kill(-pid, SIGKILL);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  return result_files(out);
}

TEST_F(BatchCli, AKilledRunResumesWithoutRedoingFinishedJobs) {
  const std::string list = jobs(slow_jobs(6));
  const fs::path out = dir_.path() / "out";
  const pid_t pid = spawn({UAVPLAN_CLI, "batch", list, "--no-timings", "--out", out.string()},
                          dir_.file("killed.log"));
  const std::size_t left = kill_after(pid, out, 2);
  ASSERT_GE(left, 2u);
  ASSERT_LT(left, 6u) << "the run finished before it was killed; make the jobs slower";
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  const CliRun resumed =
      run_cli(dir_, "batch " + quote(list) + " --no-timings --out " + quote(out.string()));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_TRUE(contains(resumed.out, "planned    " + std::to_string(6 - left) + " now, " +
                                        std::to_string(left) + " already done"))
      << resumed.out;
  // The same files as a run never interrupted.
  const CliRun whole =
      run_cli(dir_, "batch " + quote(list) + " --no-timings --out " + quote(dir_.file("whole")));
  ASSERT_EQ(whole.code, 0) << whole.err;
  const auto resumed_files = files_of(out);
  EXPECT_EQ(resumed_files, files_of(dir_.file("whole")));
}

// One process, no MPI: an experiment run again with --resume reads every run back and writes
// the same bytes; without --resume the same command writes them too, less DIR/jobs/.
TEST_F(BatchCli, ExperimentResumeReadsBackEveryFinishedRun) {
  const std::string args = "experiment table4 --n 8 --runs 1 --no-plots --no-timings";
  const fs::path out = dir_.path() / "out", plain = dir_.path() / "plain";
  const CliRun first = run_cli(dir_, args + " --resume --out " + quote(out.string()));
  ASSERT_EQ(first.code, 0) << first.err;
  EXPECT_TRUE(contains(first.out, "planned    4 runs now, 0 already done")) << first.out;
  const auto files = files_of(out);
  const CliRun again = run_cli(dir_, args + " --resume --out " + quote(out.string()));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_TRUE(contains(again.out, "planned    0 runs now, 4 already done")) << again.out;
  EXPECT_EQ(files_of(out), files);
  ASSERT_EQ(run_cli(dir_, args + " --out " + quote(plain.string())).code, 0);
  auto without_jobs = files;
  std::erase_if(without_jobs, [](const auto& f) { return f.first.starts_with("jobs/"); });
  EXPECT_EQ(without_jobs.size(), files.size() - 4);
  EXPECT_EQ(files_of(plain), without_jobs);
}

#ifdef UAVPLAN_MPI_CLI
// `mpirun -np N uavplan-mpi ARGS`.
std::string mpirun(int ranks, const std::string& args) {
  return std::string(UAVPLAN_MPIEXEC) + " --allow-run-as-root --oversubscribe -np " +
         std::to_string(ranks) + " " + quote(UAVPLAN_MPI_CLI) + " " + args;
}

// The same as an argv for spawn: mpirun, the ranks, uavplan-mpi, the words of args, --out out.
std::vector<std::string> mpirun_argv(int ranks, const std::string& args, const fs::path& out) {
  std::vector<std::string> argv = {UAVPLAN_MPIEXEC, "--allow-run-as-root", "--oversubscribe",
                                   "-np",           std::to_string(ranks), UAVPLAN_MPI_CLI};
  std::istringstream words(args);
  for (std::string w; words >> w;) argv.push_back(w);
  argv.insert(argv.end(), {"--out", out.string()});
  return argv;
}

CliRun run_shell(const TempDir& dir, const std::string& cmd) {
  const std::string out = dir.file("sh_stdout.txt"), err = dir.file("sh_stderr.txt");
  const int status =
      std::system((cmd + " >" + quote(out) + " 2>" + quote(err) + " </dev/null").c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

TEST_F(BatchCli, MpiRankCountsGiveByteIdenticalFiles) {
  std::string text;
  for (int i = 0; i < 7; ++i) {
    text += json{{"id", "j" + std::to_string(i)},
                 {"algo", i % 2 ? "ga" : "astar"},
                 {"seed", 11 + i},
                 {"n", 8 + i % 4}}
                .dump() +
            "\n";
  }
  // The eighth job (index 7) fails: on rank 1 of 2 and of 3.
  text += "{\"id\": \"broken\", \"scenario\": \"missing.json\"}\n";
  const std::string list = jobs(text);
  const CliRun single =
      run_cli(dir_, "batch " + quote(list) + " --no-timings --out " + quote(dir_.file("single")));
  EXPECT_EQ(single.code, 2) << single.err;
  const auto expected = files_of(dir_.file("single"));
  ASSERT_EQ(expected.size(), 9u);
  for (int ranks : {1, 2, 3}) {
    const std::string out = dir_.file("np" + std::to_string(ranks));
    const CliRun r = run_shell(
        dir_, mpirun(ranks, "batch " + quote(list) + " --no-timings --out " + quote(out)));
    EXPECT_EQ(r.code, 2) << ranks << " ranks: " << r.err;
    EXPECT_TRUE(contains(r.err, "job broken failed: ")) << r.err;
    EXPECT_TRUE(contains(r.out, "8 jobs: 7 solved")) << r.out;
    EXPECT_EQ(files_of(out), expected) << ranks << " ranks";
  }
}

TEST_F(BatchCli, MpiKilledRunResumesWithoutRedoingFinishedJobs) {
  const std::string list = jobs(slow_jobs(8));
  const fs::path out = dir_.path() / "out";
  const pid_t pid = spawn({UAVPLAN_MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-np", "2",
                           UAVPLAN_MPI_CLI, "batch", list, "--no-timings", "--out", out.string()},
                          dir_.file("killed.log"));
  const std::size_t left = kill_after(pid, out, 2);
  ASSERT_GE(left, 2u);
  ASSERT_LT(left, 8u) << "the run finished before it was killed; make the jobs slower";
  const CliRun resumed = run_shell(
      dir_, mpirun(3, "batch " + quote(list) + " --no-timings --out " + quote(out.string())));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_TRUE(contains(resumed.out, "planned    " + std::to_string(8 - left) + " now, " +
                                        std::to_string(left) + " already done"))
      << resumed.out;
  const CliRun whole =
      run_cli(dir_, "batch " + quote(list) + " --no-timings --out " + quote(dir_.file("whole")));
  ASSERT_EQ(whole.code, 0) << whole.err;
  EXPECT_EQ(files_of(out), files_of(dir_.file("whole")));
}

// --- Experiments across ranks ---------------------------------------------------------------

// table4 at n = 12 with 2 runs: DP, GA, DPGA (q = 4, two budgets), 8 runs of at most 0.1 s; the
// GA's runs differ by seed, and the files hold costs, trajectories (data/table4_*_result.json),
// histories and every summary.
const std::string kExperiment = "experiment table4 --n 12 --runs 2 --no-plots --no-timings";

std::string experiment_args(const fs::path& out, const std::string& extra = "") {
  return kExperiment + " --out " + quote(out.string()) + extra;
}

// The names of the files that differ between two runs' outputs (or exist in one only), with
// each run's own directory spelt DIR (a failure's message names its path): "" when the same.
std::string differing(std::map<std::string, std::string> a, const fs::path& dir_a,
                      std::map<std::string, std::string> b, const fs::path& dir_b) {
  auto spell_dir = [](std::map<std::string, std::string>& files, const std::string& dir) {
    for (auto& [name, text] : files) {
      for (auto at = text.find(dir); at != std::string::npos; at = text.find(dir, at)) {
        text.replace(at, dir.size(), "DIR");
      }
    }
  };
  spell_dir(a, dir_a.string());
  spell_dir(b, dir_b.string());
  std::string out;
  for (const auto& [name, text] : a) {
    if (!b.count(name) || b.at(name) != text) out += name + " ";
  }
  for (const auto& [name, text] : b) {
    if (!a.count(name)) out += name + " ";
  }
  return out;
}

// The run file (DIR/jobs/*.json, --resume) whose key names this planner and run.
std::string run_file_of(const fs::path& dir, const std::string& planner, int run) {
  for (const auto& e : fs::directory_iterator(dir / "jobs")) {
    const json key = read_json_file(e.path().string())["key"];
    if (key["planner"] == planner && key["run"] == run) return e.path().filename().string();
  }
  return "";
}

TEST_F(BatchCli, MpiExperimentRankCountsGiveTheFilesOfOneProcess) {
  const fs::path single = dir_.path() / "single";
  const CliRun one = run_cli(dir_, experiment_args(single));
  ASSERT_EQ(one.code, 0) << one.err;
  const auto expected = files_of(single);
  ASSERT_GT(expected.count("data/table4_dp_result.json"), 0u);
  for (int ranks : {1, 2, 3}) {
    const fs::path out = dir_.path() / ("np" + std::to_string(ranks));
    const CliRun r = run_shell(dir_, mpirun(ranks, experiment_args(out)));
    EXPECT_EQ(r.code, 0) << ranks << " ranks: " << r.err;
    EXPECT_EQ(differing(files_of(out), out, expected, single), "") << ranks << " ranks";
  }
}

// A run whose file cannot be written (a directory holds its name) fails, as a batch job whose
// result cannot be written does: named with its reason, the other runs are kept, and the files
// are still the same for every rank count. The GA's second run is job 5 of 8: rank 1 of 2, rank
// 2 of 3.
TEST_F(BatchCli, MpiExperimentFailedRunIsNamedAndTheOthersAreKept) {
  const fs::path probe = dir_.path() / "probe";
  ASSERT_EQ(run_cli(dir_, experiment_args(probe, " --resume")).code, 0);
  const std::string blocked = run_file_of(probe, "ga", 1);
  ASSERT_FALSE(blocked.empty());
  auto run_blocked = [&](const fs::path& out, int ranks) {
    fs::create_directories(out / "jobs" / blocked);
    return ranks == 0 ? run_cli(dir_, experiment_args(out, " --resume"))
                      : run_shell(dir_, mpirun(ranks, experiment_args(out, " --resume")));
  };
  const fs::path single = dir_.path() / "single";
  const CliRun one = run_blocked(single, 0);
  EXPECT_EQ(one.code, 5) << one.err;
  EXPECT_TRUE(contains(one.err, "run table4 GA, table4, run 2 failed: ")) << one.err;
  const auto expected = files_of(single);
  const std::string csv = expected.at("runs.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 7) << csv;  // header + the 7 others
  for (int ranks : {2, 3}) {
    const fs::path out = dir_.path() / ("np" + std::to_string(ranks));
    const CliRun r = run_blocked(out, ranks);
    EXPECT_EQ(r.code, 5) << ranks << " ranks: " << r.err;
    EXPECT_TRUE(contains(r.err, "run table4 GA, table4, run 2 failed: ")) << r.err;
    EXPECT_EQ(differing(files_of(out), out, expected, single), "") << ranks << " ranks";
  }
}

// A file rank 0 alone fails to write after a gather (here stages' data, while rank 1 waits in
// table4's gather) ends the MPI job with the write's exit code instead of leaving rank 1 waiting
// (a hang would fail the test by its ctest timeout).
TEST_F(BatchCli, MpiExperimentWriteFailureOnRankZeroEndsTheJob) {
  const std::string cmd =
      std::string(UAVPLAN_MPIEXEC) +
      " --allow-run-as-root --oversubscribe -np 2 -x UAVPLAN_FAULT_WRITE_LIMIT_BYTES=1000 " +
      quote(UAVPLAN_MPI_CLI) +
      " experiment all --runs 1 --table2-n 6 --stages-q 1 --n 8 --max-r 1 --scaling-runs 1 "
      "--no-plots --out " +
      quote(dir_.file("out"));
  const CliRun r = run_shell(dir_, cmd);
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_TRUE(contains(r.err, "rank 0: error: ")) << r.err;
  EXPECT_TRUE(contains(r.err, "stages_summary.json")) << r.err;
}

// A 3-rank resume of the experiment `args` into out, of which `left` of `total` runs are done:
// it plans exactly the others and writes the files of one process never interrupted.
void BatchCli::expect_mpi_resume_completes(const std::string& args, const fs::path& out,
                                           std::size_t total, std::size_t left) {
  const CliRun resumed = run_shell(dir_, mpirun(3, args + " --out " + quote(out.string())));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_TRUE(contains(resumed.out, "planned    " + std::to_string(total - left) + " runs now, " +
                                        std::to_string(left) + " already done"))
      << resumed.out;
  const fs::path whole = dir_.path() / "whole";
  const CliRun uninterrupted = run_cli(dir_, args + " --out " + quote(whole.string()));
  ASSERT_EQ(uninterrupted.code, 0) << uninterrupted.err;
  EXPECT_EQ(differing(files_of(out), out, files_of(whole), whole), "");
}

TEST_F(BatchCli, MpiKilledExperimentResumesWithoutRedoingFinishedRuns) {
  // 24 runs of some 50 ms (6 runs of the 4 planners): killed after 2, a few more may finish.
  const std::string args = "experiment table4 --n 12 --runs 6 --no-plots --no-timings --resume";
  const fs::path out = dir_.path() / "out";
  const std::size_t left =
      kill_after(spawn(mpirun_argv(2, args, out), dir_.file("killed.log")), out, 2);
  ASSERT_GE(left, 2u);
  ASSERT_LT(left, 24u) << "the run finished before it was killed; make the runs slower";
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  expect_mpi_resume_completes(args, out, 24, left);
}

// SIGTERM to mpirun (what a batch system sends at the end of a job's time): Open MPI passes it on
// to the ranks, which stop between runs as one process does; rank 0 writes complete files marked
// interrupted, no temporary is left, and a resume with another rank count plans only the runs
// still missing and gives the files of a run never interrupted.
TEST_F(BatchCli, MpiExperimentStoppedBySigtermToMpirunResumes) {
  // 120 runs of some 20 ms (30 runs of the 4 planners at n = 20).
  const std::string args = "experiment table4 --n 20 --runs 30 --no-plots --no-timings --resume";
  const fs::path out = dir_.path() / "out";
  const pid_t pid = spawn(mpirun_argv(2, args, out), dir_.file("stopped.log"));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (result_files(out) < 4 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGTERM);  // mpirun alone, not its process group
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string log = read_text(dir_.file("stopped.log"));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0) << log;
  const std::size_t left = result_files(out);
  ASSERT_LT(left, 120u) << "the run finished before the signal reached it; make the runs slower";
  ASSERT_TRUE(fs::exists(out / "summary.json")) << log;
  EXPECT_EQ(read_json_file((out / "summary.json").string())["interrupted_by_signal"], 15) << log;
  EXPECT_TRUE(contains(read_text((out / "report.md").string()), "nterrupted")) << log;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    EXPECT_FALSE(hidden(e.path())) << "a temporary was left: " << e.path();
  }
  expect_mpi_resume_completes(args, out, 120, left);
}
#endif

}  // namespace
