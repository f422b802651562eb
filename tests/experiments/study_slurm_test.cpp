// Studies on Slurm without a cluster: the study file's "slurm" object, the job script, the
// manifest of a submission (a stand-in sbatch and squeue), resubmission and collection.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sys/stat.h>

#include "loom/core/errors.hpp"
#include "loom/experiments/study/run_plan.hpp"
#include "loom/experiments/study/run_summary.hpp"
#include "loom/experiments/study/slurm_backend.hpp"
#include "loom/experiments/study/study.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::experiments;
namespace fs = std::filesystem;

namespace {

std::string write_study(const std::string& dir, const std::string& slurm) {
  test::write_text(dir, "sheet.json", R"({"cloths": [{"sheet": {"nx": 2, "ny": 2}}], "end_frame": 50})");
  return test::write_text(dir, "study.json",
                          R"({"scenes": ["sheet.json"], "frames": 2,
                              "sweeps": [{"key": "cloths[0].remesh.sizing.refine_angle", "values": [0.2, 0.4]}])" +
                              (slurm.empty() ? std::string() : ", \"slurm\": " + slurm) + "}");
}

std::string config_error(const std::string& path) {
  try {
    load_study(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// A stand-in program: a shell script in `dir`.
std::string fake(const std::string& dir, const std::string& name, const std::string& body) {
  const std::string p = test::write_text(dir, name, "#!/bin/sh\n" + body + "\n");
  chmod(p.c_str(), 0755);
  return p;
}

struct FakeCluster {
  std::string dir, queue;  // queue: the lines the fake squeue prints ("<job>|<index>|<STATE>")
  SlurmOptions opt;
  explicit FakeCluster(const std::string& d, const std::string& study) : dir(d), queue(d + "/queue.txt") {
    test::write_text(dir, "queue.txt", "");
    opt.out_dir = dir + "/out";
    opt.loom_exe = "/opt/loom/bin/loom";
    opt.study_file = study;
    // Job ids 4242, 4243, ...
    opt.commands.sbatch = fake(dir, "sbatch",
                               "cp \"$2\" " + dir + "/submitted.sh; n=$(cat " + dir + "/job 2>/dev/null || echo 4241); "
                               "n=$((n + 1)); echo $n >" + dir + "/job; echo \"$n;loomtest\"");
    opt.commands.squeue = fake(dir, "squeue", "cat " + queue);
    opt.commands.sacct = fake(dir, "sacct", "echo 'Slurm accounting storage is disabled' >&2; exit 1");
  }
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

bool has_line(const std::string& text, const std::string& line) {
  for (const auto& l : lines_of(text))
    if (l == line) return true;
  return false;
}

}  // namespace

TEST(StudySlurmSpec, DefaultsAndValues) {
  const std::string dir = test::temp_dir();
  StudySpec none = load_study(write_study(dir, ""));
  EXPECT_EQ(none.slurm.time, "01:00:00");
  EXPECT_EQ(none.slurm.mem, "2G");
  EXPECT_EQ(none.slurm.cpus_per_task, 1);
  EXPECT_TRUE(none.slurm.partition.empty());
  StudySpec s = load_study(write_study(
      dir, R"({"partition": "short", "time": "1-02:00:00", "cpus_per_task": 4, "mem": "512M", "account": "cloth",
               "job_name": "abl", "extra": ["--qos=low", "--exclusive"]})"));
  EXPECT_EQ(s.slurm.partition, "short");
  EXPECT_EQ(s.slurm.time, "1-02:00:00");
  EXPECT_EQ(s.slurm.cpus_per_task, 4);
  EXPECT_EQ(s.slurm.mem, "512M");
  EXPECT_EQ(s.slurm.account, "cloth");
  EXPECT_EQ(s.slurm.extra, (std::vector<std::string>{"--qos=low", "--exclusive"}));
}

TEST(StudySlurmSpec, BadKeysAndValuesNameTheKeyPath) {
  const std::string dir = test::temp_dir();
  std::string e = config_error(write_study(dir, R"({"partion": "short"})"));
  EXPECT_NE(e.find("slurm.partion"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'partition'"), std::string::npos) << e;
  e = config_error(write_study(dir, R"({"time": "one hour"})"));
  EXPECT_NE(e.find("slurm.time"), std::string::npos) << e;
  e = config_error(write_study(dir, R"({"time": "1:2:3:4"})"));
  EXPECT_NE(e.find("slurm.time"), std::string::npos) << e;
  e = config_error(write_study(dir, R"({"mem": "2GB"})"));
  EXPECT_NE(e.find("slurm.mem"), std::string::npos) << e;
  e = config_error(write_study(dir, R"({"cpus_per_task": 0})"));
  EXPECT_NE(e.find("slurm.cpus_per_task"), std::string::npos) << e;
  e = config_error(write_study(dir, R"({"partition": "a b"})"));
  EXPECT_NE(e.find("slurm.partition"), std::string::npos) << e;
  e = config_error(write_study(dir, R"({"extra": ["--qos=x\n#SBATCH --mem=1T"]})"));
  EXPECT_NE(e.find("slurm.extra"), std::string::npos) << e;
  e = config_error(write_study(dir, R"("long")"));
  EXPECT_NE(e.find("slurm"), std::string::npos) << e;
  for (const char* ok : {"30", "30:00", "01:00:00", "2-0", "2-01:30", "2-01:30:00", "UNLIMITED"})
    EXPECT_TRUE(slurm_time_ok(ok)) << ok;
  for (const char* bad : {"", ":30", "1-", "-1", "1:2:3:4", "1-2-3", "1h"}) EXPECT_FALSE(slurm_time_ok(bad)) << bad;
}

TEST(StudySlurm, JobScriptHasResourcesAndOneCasePerTask) {
  const std::string dir = test::temp_dir();
  SlurmSpec spec;
  spec.partition = "short";
  spec.account = "cloth";
  spec.time = "00:30:00";
  spec.cpus_per_task = 2;
  spec.mem = "";
  spec.extra = {"--qos=low"};
  SlurmOptions opt;
  opt.out_dir = dir + "/out";
  opt.study_file = dir + "/ablation.json";
  opt.throttle = 3;
  std::vector<SlurmTask> tasks = {{0, "a__baseline", dir + "/out/runs/a__baseline", {"/bin/loom", "run", "x y.json"}},
                                  {1, "a__it's", dir + "/out/runs/a__it's", {"/bin/loom", "run", "--resume"}}};
  const std::string s = slurm_job_script(tasks, spec, opt);
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_TRUE(has_line(s, "#SBATCH --job-name=loom-ablation")) << s;
  EXPECT_TRUE(has_line(s, "#SBATCH --array=0-1%3")) << s;
  EXPECT_TRUE(has_line(s, "#SBATCH --time=00:30:00")) << s;
  EXPECT_TRUE(has_line(s, "#SBATCH --cpus-per-task=2")) << s;
  EXPECT_TRUE(has_line(s, "#SBATCH --partition=short")) << s;
  EXPECT_TRUE(has_line(s, "#SBATCH --account=cloth")) << s;
  EXPECT_TRUE(has_line(s, "#SBATCH --qos=low")) << s;
  EXPECT_TRUE(has_line(s, "#SBATCH --output=" + dir + "/out/slurm/logs/%A_%a.out")) << s;
  EXPECT_EQ(s.find("--mem"), std::string::npos) << s;  // "": none asked
  EXPECT_NE(s.find("  0) run='a__baseline'; dir='" + dir + "/out/runs/a__baseline'; set -- '/bin/loom' 'run' 'x y.json' ;;"),
            std::string::npos) << s;
  EXPECT_NE(s.find("run='a__it'\\''s'"), std::string::npos) << s;  // quoted for sh
  opt.throttle = 0;
  EXPECT_TRUE(has_line(slurm_job_script(tasks, SlurmSpec{}, opt), "#SBATCH --array=0-1"));
  EXPECT_TRUE(has_line(slurm_job_script(tasks, SlurmSpec{}, opt), "#SBATCH --mem=2G"));
  EXPECT_THROW(slurm_job_script({}, spec, opt), Error);
}

// The job script really runs a task's argument list (a stand-in program instead of loom) with
// output to the run's log.txt, and records its exit code.
TEST(StudySlurm, JobScriptRunsItsTaskAndRecordsTheExitCode) {
  const std::string dir = test::temp_dir();
  SlurmOptions opt;
  opt.out_dir = dir + "/out";
  fs::create_directories(dir + "/out/runs/r");
  const std::string prog = fake(dir, "prog", "echo \"args: $*\"; exit 3");
  const std::string script =
      test::write_text(dir, "job.sh", slurm_job_script({{0, "r", dir + "/out/runs/r", {prog, "a b", "c"}}}, SlurmSpec{}, opt));
  auto r = test::run_command("SLURM_ARRAY_TASK_ID=0 bash " + script);
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_EQ(test::read_file(dir + "/out/runs/r/log.txt"), "args: a b c\n");
  EXPECT_EQ(test::read_file(dir + "/out/slurm/exit/r"), "3\n");
  r = test::run_command("SLURM_ARRAY_TASK_ID=7 bash " + script);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("no run for array index 7"), std::string::npos) << r.out;
}

TEST(StudySlurm, SubmissionWritesManifestAndResubmitsOnlyWhatIsIncomplete) {
  const std::string dir = test::temp_dir();
  const std::string study = write_study(dir, R"({"partition": "short", "time": "10"})");
  const StudySpec spec = load_study(study);
  const auto runs = expand_study(spec, dir);
  ASSERT_EQ(runs.size(), 3u);
  FakeCluster c(dir, study);
  c.opt.throttle = 2;
  const SlurmSubmission s = submit_study_to_slurm(runs, spec.slurm, c.opt);
  EXPECT_EQ(s.job_id, "4242");
  EXPECT_EQ(s.submitted, (std::vector<std::string>{"sheet__baseline", "sheet__refine_angle=0.2", "sheet__refine_angle=0.4"}));
  EXPECT_EQ(s.script, dir + "/out/slurm/array_1.sh");
  const std::string script = test::read_file(dir + "/submitted.sh");
  EXPECT_EQ(script, test::read_file(s.script));
  EXPECT_TRUE(has_line(script, "#SBATCH --array=0-2%2")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --partition=short")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --time=10")) << script;
  EXPECT_NE(script.find("'/opt/loom/bin/loom' 'run'"), std::string::npos) << script;

  const core::json m = core::read_json_file(dir + "/out/slurm/manifest.json");
  ASSERT_EQ(m["submissions"].size(), 1u);
  const core::json& sub = m["submissions"][0];
  EXPECT_EQ(sub["job_id"], "4242");
  EXPECT_EQ(sub["script"], "array_1.sh");
  ASSERT_EQ(sub["tasks"].size(), 3u);
  EXPECT_EQ(sub["tasks"][1]["index"], 1);
  EXPECT_EQ(sub["tasks"][1]["run"], "sheet__refine_angle=0.2");
  // The local backend's arguments: a fresh run starts with --overwrite.
  const std::string run_dir = dir + "/out/runs/sheet__refine_angle=0.2";
  EXPECT_EQ(sub["tasks"][1]["args"].get<std::vector<std::string>>(),
            (std::vector<std::string>{"/opt/loom/bin/loom", "run", run_dir + "/scene.json", "--out", run_dir, "--overwrite"}));
  EXPECT_EQ(sub["tasks"][1]["args"].get<std::vector<std::string>>(),
            run_arguments(runs[1], run_dir, "/opt/loom/bin/loom", true));
  EXPECT_TRUE(fs::exists(run_dir + "/scene.json"));

  // Task 0 still runs; task 1 completed; task 2 vanished unfinished: only it is submitted again,
  // resumed from its checkpoint.
  test::write_text(dir, "queue.txt", "4242|0|RUNNING\n999|0|PENDING\n");
  test::write_text(run_dir, "telemetry.jsonl", "{\"frame\": 0}\n{\"frame\": 1, \"wall_s\": 0.1}\n");
  write_run_summary(run_dir);
  const SlurmSubmission again = submit_study_to_slurm(runs, spec.slurm, c.opt);
  EXPECT_EQ(again.submitted, (std::vector<std::string>{"sheet__refine_angle=0.4"}));
  EXPECT_EQ(again.in_flight, (std::vector<std::string>{"sheet__baseline"}));
  EXPECT_EQ(again.statuses[0].state, "running");
  EXPECT_TRUE(again.statuses[1].skipped);
  const core::json m2 = core::read_json_file(dir + "/out/slurm/manifest.json");
  ASSERT_EQ(m2["submissions"].size(), 2u);
  EXPECT_EQ(m2["submissions"][1]["script"], "array_2.sh");
  EXPECT_EQ(m2["submissions"][1]["job_id"], "4243");
  EXPECT_EQ(m2["submissions"][1]["tasks"][0]["args"].back(), "--resume");
  EXPECT_TRUE(has_line(test::read_file(dir + "/out/slurm/array_2.sh"), "#SBATCH --array=0-0%2"));

  // Nothing to submit while the rest still runs.
  test::write_text(dir, "queue.txt", "4242|0|RUNNING\n4243|0|PENDING\n");
  EXPECT_TRUE(submit_study_to_slurm(runs, spec.slurm, c.opt).job_id.empty());

  // An unanswering squeue submits nothing, since it cannot tell what still runs.
  c.opt.commands.squeue = fake(dir, "squeue_down", "echo 'slurm_load_jobs error: Unable to contact slurm controller' >&2; exit 1");
  try {
    submit_study_to_slurm(runs, spec.slurm, c.opt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Unable to contact slurm controller"), std::string::npos) << e.what();
  }
  EXPECT_EQ(core::read_json_file(dir + "/out/slurm/manifest.json")["submissions"].size(), 2u);
}

TEST(StudySlurm, FailingSbatchRecordsNothing) {
  const std::string dir = test::temp_dir();
  const std::string study = write_study(dir, "");
  const StudySpec spec = load_study(study);
  FakeCluster c(dir, study);
  c.opt.commands.sbatch = fake(dir, "sbatch_bad", "echo 'sbatch: error: invalid partition specified: nope' >&2; exit 1");
  try {
    submit_study_to_slurm(expand_study(spec, dir), spec.slurm, c.opt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("invalid partition specified: nope"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(slurm_submitted(c.opt.out_dir));
  c.opt.commands.sbatch = dir + "/no_such_sbatch";
  EXPECT_THROW(submit_study_to_slurm(expand_study(spec, dir), spec.slurm, c.opt), Error);
}

// --collect on a folder with one run completed, one failed, one still queued and one never
// finished: the summary has the finished rows as the local backend writes them and says what
// the others are; each of those is reported by id.
TEST(StudySlurm, CollectReportsFinishedAndMissingRuns) {
  const std::string dir = test::temp_dir();
  test::write_text(dir, "sheet.json", R"({"cloths": [{"sheet": {"nx": 2, "ny": 2}}], "end_frame": 50})");
  const std::string study = test::write_text(
      dir, "study.json",
      R"({"scenes": ["sheet.json"], "frames": 2, "sweeps": [{"key": "cloths[0].remesh.sizing.refine_angle", "values": [0.1, 0.2, 0.3]}]})");
  const StudySpec spec = load_study(study);
  const auto runs = expand_study(spec, dir);
  ASSERT_EQ(runs.size(), 4u);
  FakeCluster c(dir, study);
  EXPECT_THROW(collect_slurm_study(runs, c.opt), Error);  // never submitted
  ASSERT_EQ(submit_study_to_slurm(runs, spec.slurm, c.opt).submitted.size(), 4u);
  const std::string telemetry = "{\"frame\": 0, \"faces\": 8}\n{\"frame\": 1, \"faces\": 8, \"wall_s\": 0.1}\n"
                                "{\"frame\": 2, \"faces\": 10, \"wall_s\": 0.1}\n";
  const std::string d0 = study_run_dir(c.opt.out_dir, runs[0]), d1 = study_run_dir(c.opt.out_dir, runs[1]);
  test::write_text(d0, "telemetry.jsonl", telemetry);
  write_run_summary(d0);
  test::write_text(d1, "telemetry.jsonl", telemetry);
  write_run_summary(d1, "the solver diverged");
  test::write_text(dir + "/out/slurm/exit", runs[1].id, "1\n");
  test::write_text(dir, "queue.txt", "4242|2|PENDING\n");
  const SlurmCollection col = collect_slurm_study(runs, c.opt);
  ASSERT_EQ(col.statuses.size(), 4u);
  EXPECT_TRUE(col.queue_note.empty());
  EXPECT_EQ(col.statuses[0].exit_code, 0);
  EXPECT_EQ(col.statuses[0].state, "");
  EXPECT_EQ(col.statuses[1].exit_code, 1);
  EXPECT_EQ(col.statuses[2].state, "pending");
  EXPECT_EQ(col.statuses[3].state, "not finished");
  EXPECT_EQ(col.incomplete, (std::vector<std::string>{runs[1].id + ": failed (exit 1): the solver diverged", runs[2].id + ": pending",
                                                      runs[3].id + ": not finished"}));
  write_study_summary(col.statuses, c.opt.out_dir);
  const auto csv = lines_of(test::read_file(dir + "/out/summary.csv"));
  ASSERT_EQ(csv.size(), 5u);
  EXPECT_EQ(csv[1].rfind("baseline,sheet,ok,2,", 0), 0u) << csv[1];
  EXPECT_EQ(csv[2].rfind("refine_angle=0.1,sheet,failed (exit 1),2,", 0), 0u) << csv[2];
  EXPECT_EQ(csv[3].rfind("refine_angle=0.2,sheet,pending,", 0), 0u) << csv[3];
  EXPECT_EQ(csv[4].rfind("refine_angle=0.3,sheet,not finished,", 0), 0u) << csv[4];

  // Without an answering squeue the folders tell; the note says why.
  c.opt.commands.squeue = dir + "/no_such_squeue";
  const SlurmCollection blind = collect_slurm_study(runs, c.opt);
  EXPECT_NE(blind.queue_note.find("no_such_squeue"), std::string::npos) << blind.queue_note;
  EXPECT_EQ(blind.statuses[2].state, "not finished");
  EXPECT_EQ(blind.statuses[0].exit_code, 0);
}
