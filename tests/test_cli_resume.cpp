// End-to-end: `droplet run` stopped by SIGINT, SIGTERM or SIGKILL, or finished, and then
// `droplet resume` gives the same series.csv, droplet.pvd and every frame, byte for byte, as a
// run never stopped; a checkpoint of another program, a changed scene.yaml or another --set is
// refused with a message saying why.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "tests/cli_process.h"

namespace {

namespace fs = std::filesystem;
using namespace droplet::cli_test;

// 0.03 s of the default scene at a coarse spacing: 4 frames, a checkpoint every 0.004 s.
const std::vector<std::string> kScene = {"-q",
                                         "--set",
                                         "fluid.particle_spacing=4e-4",
                                         "--set",
                                         "time.end=0.03",
                                         "--set",
                                         "time.output_interval=0.01",
                                         "--set",
                                         "time.checkpoint_interval=0.004"};

class CliResume : public CliTest {
 protected:
  Result run(const fs::path& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"run", "-o", out.string()};
    args.insert(args.end(), kScene.begin(), kScene.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return droplet(args);
  }

  // Starts `droplet run` on its own, sends `signal` once `file` exists, returns the wait status.
  int run_and_signal(const fs::path& out, int signal, const fs::path& file,
                     std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {kBinary.string(), "run", "-o", out.string()};
    args.insert(args.end(), kScene.begin(), kScene.end());
    args.insert(args.end(), extra.begin(), extra.end());
    const fs::path err = dir_ / ("signal-stderr-" + std::to_string(signal) + ".txt");
    const pid_t child = fork();
    if (child == 0) {
      if (!freopen("/dev/null", "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(99);
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(kBinary.c_str(), argv.data());
      _exit(98);
    }
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(5);
    while (!fs::exists(file) && std::chrono::steady_clock::now() < give_up) {
      int status = 0;
      if (waitpid(child, &status, WNOHANG) == child) return status;  // ended first
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    kill(child, signal);
    int status = 0;
    waitpid(child, &status, 0);
    last_stderr_ = read_text(err);
    return status;
  }

  // The files a run leaves, all equal byte for byte.
  void expect_same_run(const fs::path& a, const fs::path& b) {
    EXPECT_EQ(read_text(b / "series.csv"), read_text(a / "series.csv"));
    EXPECT_EQ(read_text(b / "droplet.pvd"), read_text(a / "droplet.pvd"));
    EXPECT_EQ(read_text(b / "scene.yaml"), read_text(a / "scene.yaml"));
    std::vector<std::string> frames_a, frames_b;
    for (const auto& e : fs::directory_iterator(a / "frames"))
      frames_a.push_back(e.path().filename());
    for (const auto& e : fs::directory_iterator(b / "frames"))
      frames_b.push_back(e.path().filename());
    std::sort(frames_a.begin(), frames_a.end());
    std::sort(frames_b.begin(), frames_b.end());
    ASSERT_EQ(frames_b, frames_a);
    ASSERT_EQ(frames_a.size(), 4u);
    for (const std::string& f : frames_a)
      EXPECT_EQ(read_text(b / "frames" / f), read_text(a / "frames" / f)) << f;
  }

  std::string last_stderr_;
};

TEST_F(CliResume, SigintThenResumeIsBitIdenticalToARunNeverStopped) {
  const fs::path whole = dir_ / "whole", stopped = dir_ / "stopped";
  ASSERT_EQ(run(whole).exit_code, 0);
  const int status = run_and_signal(stopped, SIGINT, stopped / "frames" / "frame_00001.vtp");
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping: " << last_stderr_;
  EXPECT_EQ(WEXITSTATUS(status), 130) << last_stderr_;
  EXPECT_NE(last_stderr_.find("stopped by SIGINT at t = "), std::string::npos) << last_stderr_;
  EXPECT_NE(last_stderr_.find("checkpoint written; go on with: droplet resume " + stopped.string()),
            std::string::npos)
      << last_stderr_;
  EXPECT_LT(read_text(stopped / "series.csv").size(), read_text(whole / "series.csv").size())
      << "the run had ended before the signal";
  const Result r = droplet({"resume", stopped.string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_NE(r.out.find("resuming from " + (stopped / "checkpoint.bin").string() + ": t = "),
            std::string::npos)
      << r;
  expect_same_run(whole, stopped);
}

TEST_F(CliResume, SigtermStopsAfterTheStepToo) {
  const fs::path stopped = dir_ / "stopped";
  const int status = run_and_signal(stopped, SIGTERM, stopped / "frames" / "frame_00001.vtp");
  ASSERT_TRUE(WIFEXITED(status)) << last_stderr_;
  EXPECT_EQ(WEXITSTATUS(status), 130) << last_stderr_;
  EXPECT_NE(last_stderr_.find("stopped by SIGTERM"), std::string::npos) << last_stderr_;
}

TEST_F(CliResume, SigkillThenResumeIsBitIdenticalToARunNeverStopped) {
  const fs::path whole = dir_ / "whole", killed = dir_ / "killed";
  ASSERT_EQ(run(whole).exit_code, 0);
  const int status = run_and_signal(killed, SIGKILL, killed / "frames" / "frame_00002.vtp");
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run had ended before the kill";
  // What a kill leaves is readable as it is: the index lists whole frames only.
  const Result m = droplet({"measure", killed.string()});
  EXPECT_EQ(m.exit_code, 0) << m;
  const Result r = droplet({"resume", killed.string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r;
  expect_same_run(whole, killed);
}

TEST_F(CliResume, FinishedRunGoesOnToALaterEndAsOneLongerRun) {
  const fs::path whole = dir_ / "whole", extended = dir_ / "extended";
  ASSERT_EQ(run(whole).exit_code, 0);
  ASSERT_EQ(run(extended, {"--set", "time.end=0.015"}).exit_code, 0);
  // Its last frame (0.015 s, between two of the longer run's) goes; the rest goes on.
  const Result r = droplet({"resume", extended.string(), "-q", "--set", "time.end=0.03"});
  ASSERT_EQ(r.exit_code, 0) << r;
  expect_same_run(whole, extended);
  // Resuming a finished run again changes nothing.
  const Result again = droplet({"resume", extended.string(), "-q"});
  ASSERT_EQ(again.exit_code, 0) << again;
  expect_same_run(whole, extended);
}

TEST_F(CliResume, MismatchesAreRefusedSayingWhy) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run(out, {"--set", "time.end=0.005"}).exit_code, 0);

  Result r = droplet({"resume", out.string(), "--set", "model.tension_c=1e-4"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_NE(r.err.find("--set model.tension_c: resume changes only time.end"), std::string::npos)
      << r;

  r = droplet({"resume", out.string(), "--set", "time.end=0.001"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_NE(r.err.find("the checkpoint is at t = "), std::string::npos) << r;

  // scene.yaml edited after the run.
  const std::string scene = read_text(out / "scene.yaml");
  write_text(out / "scene.yaml", scene + "# edited\n");
  r = droplet({"resume", out.string()});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_NE(r.err.find("scene.yaml: differs from the scene in "), std::string::npos) << r;
  write_text(out / "scene.yaml", scene);

  // Another program's checkpoint: the build hash differs.
  std::string checkpoint = read_text(out / "checkpoint.bin");
  const std::size_t at = checkpoint.find("(build ");
  ASSERT_NE(at, std::string::npos);
  checkpoint[at + 7] = checkpoint[at + 7] == '0' ? '1' : '0';
  write_text(out / "checkpoint.bin", checkpoint);
  r = droplet({"resume", out.string()});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_NE(r.err.find("; a resumed run goes on bit for bit only with the program that began it"),
            std::string::npos)
      << r;

  fs::remove(out / "checkpoint.bin");
  r = droplet({"resume", out.string()});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_NE(r.err.find("checkpoint.bin: no checkpoint"), std::string::npos) << r;
}

}  // namespace
