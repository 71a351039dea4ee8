#include "batch/batch.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/subprocess.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

namespace fs = std::filesystem;

void MakeSpecimen(const fs::path& folder) {
  fs::create_directories(folder / "images");
}

void WriteRunRecord(const fs::path& folder, const std::string& json) {
  WriteFileAtomically(folder / "logs" / "run.json", json);
}

void WriteScript(const fs::path& path, const std::string& body) {
  WriteFileAtomically(path, "#!/bin/sh\n" + body + "\n");
  fs::permissions(path, fs::perms::owner_all);
}

TEST(Collection, FindsSpecimenSubfoldersSortedAndSkipsOthers) {
  const fs::path dir = testing::FreshTempDir("batch_collection");
  MakeSpecimen(dir / "wasp");
  MakeSpecimen(dir / "ant");
  fs::create_directories(dir / "notes");              // not a specimen
  MakeSpecimen(dir / ".ento3d-batch");                // hidden
  WriteFileAtomically(dir / "fly" / "rig.yaml", "");  // rig.yaml is enough
  const auto specimens = FindSpecimens(dir);
  ASSERT_EQ(specimens.size(), 3u);
  EXPECT_EQ(specimens[0].name, "ant");
  EXPECT_EQ(specimens[1].name, "fly");
  EXPECT_EQ(specimens[2].name, "wasp");
  EXPECT_TRUE(specimens[0].path.is_absolute());
  EXPECT_EQ(BatchStateFolder(dir), fs::absolute(dir) / ".ento3d-batch");
}

TEST(Collection, ReadsListFilesAndNamesBadLines) {
  const fs::path dir = testing::FreshTempDir("batch_list");
  MakeSpecimen(dir / "a" / "bee");
  MakeSpecimen(dir / "b" / "moth");
  WriteFileAtomically(dir / "list.txt", "# my specimens\n a/bee \n\n" +
                                            (dir / "b/moth/").string() + "\n");
  const auto specimens = FindSpecimens(dir / "list.txt");
  ASSERT_EQ(specimens.size(), 2u);
  EXPECT_EQ(specimens[0].name, "bee");
  EXPECT_EQ(specimens[1].path, dir / "b" / "moth");

  WriteFileAtomically(dir / "bad.txt", "a/bee\nmissing\n");
  try {
    FindSpecimens(dir / "bad.txt");
    FAIL() << "no error for a missing folder";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt:2"), std::string::npos)
        << e.what();
  }
  MakeSpecimen(dir / "c" / "bee");
  WriteFileAtomically(dir / "dup.txt", "a/bee\nc/bee\n");
  EXPECT_THROW(FindSpecimens(dir / "dup.txt"), FileError);
  EXPECT_THROW(FindSpecimens(dir / "nothing-here"), FileError);
}

TEST(RunStatus, ReadsRecordsAndNeverThrows) {
  const fs::path dir = testing::FreshTempDir("batch_run_status");
  EXPECT_EQ(ReadRunStatus(dir).state, RunState::kNever);
  WriteRunRecord(dir, R"({"state": "failed", "step": "mask",
                        "error": "images/v1.png: unreadable\nmore"})");
  RunStatus status = ReadRunStatus(dir);
  EXPECT_EQ(status.state, RunState::kFailed);
  EXPECT_EQ(status.step, "mask");
  EXPECT_EQ(status.error, "images/v1.png: unreadable");
  WriteRunRecord(dir, R"({"state": "done"})");
  EXPECT_EQ(ReadRunStatus(dir).state, RunState::kDone);
  WriteRunRecord(dir, "{\"state\": \"do");
  status = ReadRunStatus(dir);
  EXPECT_EQ(status.state, RunState::kFailed);
  EXPECT_NE(status.error.find("run.json"), std::string::npos);
}

TEST(SlurmScript, WritesArrayScriptThatBashAccepts) {
  SlurmJobOptions options;
  options.cpus_per_task = 4;
  options.memory_gb = 12;
  options.max_running = 3;
  options.partition = "short";
  options.run_arguments = {"--until", "mesh"};
  const std::string script =
      ArrayJobScript(options, "/opt/ento3d bin/ento3d", "/c/.b/it's/tasks.txt",
                     5, "/c/.b/slurm");
  EXPECT_NE(script.find("#SBATCH --array=0-4%3\n"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --cpus-per-task=4\n"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --mem=12G\n"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --partition=short\n"), std::string::npos);
  EXPECT_NE(script.find("'/opt/ento3d bin/ento3d' run \"$specimen\" '--until' "
                        "'mesh'"),
            std::string::npos);
  EXPECT_NE(script.find("'/c/.b/it'\\''s/tasks.txt'"), std::string::npos);

  const fs::path dir = testing::FreshTempDir("batch_script");
  WriteFileAtomically(dir / "job.sbatch", script);
  EXPECT_TRUE(
      RunSubprocess({"bash", "-n", (dir / "job.sbatch").string()}).ok());

  options.time_limit = "forever";
  std::string error;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("forever"), std::string::npos);
  EXPECT_THROW(ArrayJobScript(options, "e", "t", 1, "s"), OptionError);
}

TEST(SlurmScript, TaskRunsItsSpecimenAndLogsInItsFolder) {
  // Runs the generated script with bash as Slurm would, with a fake ento3d.
  const fs::path dir = testing::FreshTempDir("batch_script_run");
  MakeSpecimen(dir / "ant");
  MakeSpecimen(dir / "bee");
  WriteFileAtomically(dir / "tasks.txt", (dir / "ant").string() + "\n" +
                                             (dir / "bee").string() + "\n");
  WriteScript(dir / "fake-ento3d", "echo \"ran $1 $2 $3\"");
  WriteFileAtomically(dir / "job.sbatch",
                      ArrayJobScript({}, dir / "fake-ento3d", dir / "tasks.txt",
                                     2, dir / "slurm"));
  SubprocessOptions env;
  env.environment = {"SLURM_ARRAY_TASK_ID=1", "SLURM_ARRAY_JOB_ID=77"};
  ASSERT_TRUE(RunSubprocess({"bash", (dir / "job.sbatch").string()}, env).ok());
  const std::string log =
      ReadFileToString(dir / "bee" / "logs" / "slurm-77_1.log");
  EXPECT_NE(log.find("ran run " + (dir / "bee").string()), std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(dir / "ant" / "logs"));
}

TEST(SlurmScript, SplitDensifyRunsEachSpecimensPartsAfterItsPreparation) {
  const fs::path dir = testing::FreshTempDir("batch_script_split");
  MakeSpecimen(dir / "ant");
  MakeSpecimen(dir / "bee");
  WriteFileAtomically(dir / "tasks.txt", (dir / "ant").string() + "\n" +
                                             (dir / "bee").string() + "\n");
  WriteScript(dir / "fake-ento3d", "echo \"ran $*\"");
  SlurmJobOptions job;
  job.dense_parts = 3;
  job.run_arguments = {"--until", "mesh", "--force", "densify"};
  const std::vector<ArrayStage> stages = SplitDenseStages(job);
  ASSERT_EQ(stages.size(), 2u);
  // The preparation stops at refine instead of the job's --until.
  const std::string prepare = ArrayJobScript(
      job, dir / "fake-ento3d", dir / "tasks.txt", 2, dir / "slurm", stages[0]);
  EXPECT_NE(prepare.find("--array=0-1\n"), std::string::npos) << prepare;
  EXPECT_NE(prepare.find("'--force' 'densify' '--until' 'refine'"),
            std::string::npos)
      << prepare;
  EXPECT_EQ(prepare.find("'mesh'"), std::string::npos) << prepare;
  // Three part tasks per specimen: task 4 is bee's second part.
  const std::string parts = ArrayJobScript(
      job, dir / "fake-ento3d", dir / "tasks.txt", 2, dir / "slurm", stages[1]);
  EXPECT_NE(parts.find("--array=0-5\n"), std::string::npos) << parts;
  WriteFileAtomically(dir / "parts.sbatch", parts);
  SubprocessOptions env;
  env.environment = {"SLURM_ARRAY_TASK_ID=4", "SLURM_ARRAY_JOB_ID=78"};
  ASSERT_TRUE(
      RunSubprocess({"bash", (dir / "parts.sbatch").string()}, env).ok());
  const std::string log =
      ReadFileToString(dir / "bee" / "logs" / "slurm-78_4.log");
  EXPECT_NE(log.find("ran run " + (dir / "bee").string() + " --dense-part 2/3"),
            std::string::npos)
      << log;
  // A run that stops before densify has nothing to split.
  job.run_arguments = {"--until", "mask"};
  EXPECT_THROW(SplitDenseStages(job), OptionError);
  job.dense_parts = -1;
  std::string error;
  EXPECT_FALSE(job.Check(&error));
}

TEST(Plan, SkipsUpToDateAndQueuedSpecimens) {
  const std::vector<SpecimenFolder> specimens = {
      {"ant", "/c/ant"}, {"bee", "/c/bee"}, {"fly", "/c/fly"}};
  const BatchPlan plan = PlanSubmission(
      specimens, [](const SpecimenFolder& s) { return s.name != "bee"; },
      {"fly"});
  ASSERT_EQ(plan.to_submit.size(), 1u);
  EXPECT_EQ(plan.to_submit[0].name, "ant");
  EXPECT_EQ(plan.up_to_date, std::vector<std::string>{"bee"});
  EXPECT_EQ(plan.queued, std::vector<std::string>{"fly"});
}

TEST(Status, CombinesRunRecordsWithTheQueue) {
  RunStatus failed{RunState::kFailed, "densify", "no poses"};
  RunStatus running{RunState::kRunning, "mesh", ""};
  RunStatus never{};
  EXPECT_EQ(DescribeSpecimen("a", never, "", "", "").state, "new");
  EXPECT_EQ(DescribeSpecimen("a", never, "5_0", "PENDING", "").state,
            "pending");
  EXPECT_EQ(DescribeSpecimen("a", running, "5_0", "RUNNING", "").state,
            "running");
  const SpecimenStatus f = DescribeSpecimen("a", failed, "5_0", "", "");
  EXPECT_EQ(f.state, "failed");
  EXPECT_EQ(f.detail, "no poses");
  // A task that left the queue while its run record says running was lost.
  const SpecimenStatus lost =
      DescribeSpecimen("a", running, "5_1", "", "OUT_OF_MEMORY");
  EXPECT_EQ(lost.state, "failed");
  EXPECT_NE(lost.detail.find("out_of_memory"), std::string::npos);
  EXPECT_EQ(DescribeSpecimen("a", never, "5_2", "", "").state, "failed");
  EXPECT_EQ(DescribeSpecimen("a", running, "", "", "").state, "running");
}

TEST(Submit, SubmitsWhatNeedsWorkRecordsItAndDoesNotResubmitQueuedTasks) {
  const fs::path dir = testing::FreshTempDir("batch_submit");
  const fs::path collection = dir / "collection";
  for (const char* name : {"ant", "bee", "fly"})
    MakeSpecimen(collection / name);
  WriteRunRecord(collection / "bee", R"({"state": "done"})");
  // Fake Slurm: sbatch prints a job id; squeue lists task 0 of job 41 as
  // running (ant), so a second submit leaves ant alone.
  WriteScript(dir / "sbatch", "echo 41");
  WriteScript(dir / "squeue", "echo '41_0 RUNNING'");
  BatchSubmitOptions options;
  options.commands.sbatch = (dir / "sbatch").string();
  options.commands.squeue = (dir / "squeue").string();
  options.commands.sacct = (dir / "no-sacct").string();
  options.ento3d_executable = "/usr/bin/true";
  const NeedsWorkFunction needs_work = [](const SpecimenFolder& s) {
    return ReadRunStatus(s.path).state != RunState::kDone;
  };

  options.dry_run = true;
  BatchSubmitSummary dry = SubmitCollection(collection, options, needs_work);
  EXPECT_EQ(dry.plan.to_submit.size(), 2u);
  EXPECT_NE(dry.script.find("--array=0-1"), std::string::npos);
  EXPECT_FALSE(fs::exists(collection / ".ento3d-batch"));

  options.dry_run = false;
  BatchSubmitSummary first = SubmitCollection(collection, options, needs_work);
  EXPECT_EQ(first.job_id, "41");
  ASSERT_EQ(first.plan.to_submit.size(), 2u);
  EXPECT_EQ(first.plan.up_to_date, std::vector<std::string>{"bee"});
  const auto records = ReadSubmissions(collection / ".ento3d-batch");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].specimens, (std::vector<std::string>{"ant", "fly"}));
  EXPECT_EQ(ReadFileToString(records[0].task_list),
            (collection / "ant").string() + "\n" +
                (collection / "fly").string() + "\n");

  // fly's task left the queue without a run record: failed, and the status
  // table says so; ant is running.
  const CollectionStatus status =
      GetCollectionStatus(collection, options.commands);
  ASSERT_EQ(status.specimens.size(), 3u);
  EXPECT_EQ(status.specimens[0].state, "running");
  EXPECT_EQ(status.specimens[1].state, "done");
  EXPECT_EQ(status.specimens[2].state, "failed");
  EXPECT_EQ(status.num_failed, 1);
  const std::string table = FormatStatusTable(status);
  EXPECT_NE(table.find("1 done, 1 pending or running, 1 failed"),
            std::string::npos)
      << table;

  // The resubmission takes only fly (ant is still running).
  WriteScript(dir / "sbatch", "echo 42");
  BatchSubmitSummary second = SubmitCollection(collection, options, needs_work);
  EXPECT_EQ(second.job_id, "42");
  EXPECT_NE(second.script_path, first.script_path);
  ASSERT_EQ(second.plan.to_submit.size(), 1u);
  EXPECT_EQ(second.plan.to_submit[0].name, "fly");
  EXPECT_EQ(second.plan.queued, std::vector<std::string>{"ant"});
  EXPECT_EQ(ReadSubmissions(collection / ".ento3d-batch").size(), 2u);
}

TEST(Submit, ClearErrorsWithoutSlurm) {
  const fs::path dir = testing::FreshTempDir("batch_no_slurm");
  MakeSpecimen(dir / "c" / "ant");
  BatchSubmitOptions options;
  options.commands.sbatch = "ento3d-no-sbatch";
  options.ento3d_executable = "/usr/bin/true";
  try {
    SubmitCollection(dir / "c", options,
                     [](const SpecimenFolder&) { return true; });
    FAIL() << "no error without sbatch";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("not a Slurm submit host"),
              std::string::npos);
  }
  WriteScript(dir / "sbatch",
              "echo 'sbatch: error: Batch job submission "
              "failed: Invalid partition name' >&2; exit 1");
  options.commands.sbatch = (dir / "sbatch").string();
  try {
    SubmitCollection(dir / "c", options,
                     [](const SpecimenFolder&) { return true; });
    FAIL() << "no error for a refused submission";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Invalid partition name"),
              std::string::npos)
        << e.what();
  }
  // Nothing submitted, nothing recorded.
  EXPECT_TRUE(ReadSubmissions(dir / "c" / ".ento3d-batch").empty());
  for (const auto& entry :
       fs::directory_iterator(dir / "c" / ".ento3d-batch")) {
    EXPECT_EQ(entry.path().filename(), "slurm") << entry.path();
  }
}

}  // namespace
}  // namespace ento3d
