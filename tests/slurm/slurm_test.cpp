// scripts/slurm/submit.sh on a real one-node Slurm cluster that each test starts in its own
// scratch folder (tests/slurm/cluster.sh: munged, slurmctld, slurmd) and stops, leaving no
// daemon: a 3-scene job array; one scene split 4 ways and merged, bit-identical to the
// single-process package; a task killed with kill -9 mid-run and the job resubmitted, still
// bit-identical with nothing half-written left. Needs root (slurmd runs jobs as their users):
// skipped, saying so, otherwise.
#include "e2e/batch_compare.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

namespace btf {
namespace {

namespace fs = std::filesystem;

const std::string kScenes = BTF_SOURCE_DIR "/scenes/";
const std::string kCluster = BTF_SOURCE_DIR "/tests/slurm/cluster.sh";
const std::string kSubmit = BTF_SOURCE_DIR "/scripts/slurm/submit.sh";
// Small scenes: each task takes about a second.
const std::string kSmall = "--set btf.resolution=8 --set height.size=32 --set btf.spp=1";

std::string run(const std::string& command) {
    std::string output;
    const int status = test::runCommand(command, &output);
    EXPECT_EQ(status, 0) << command << "\n" << output;
    return output;
}

class Slurm : public testing::Test {
protected:
    void SetUp() override {
        if (geteuid() != 0)
            GTEST_SKIP() << "the slurm tests start their own cluster and need root (slurmd runs "
                            "jobs as their users); run them as root or leave out -L slurm";
        if (test::runCommand("command -v slurmctld && command -v munged") != 0)
            GTEST_SKIP() << "slurm-wlm or munge is not installed (scripts/setup.sh installs them)";
        const auto* info = testing::UnitTest::GetInstance()->current_test_info();
        // Slurm's sockets live in the state folders, and a Unix socket path has at most 107
        // bytes: a short scratch folder of its own, removed when the cluster has stopped.
        char scratch[] = "/tmp/btf-slurm-XXXXXX";
        ASSERT_NE(mkdtemp(scratch), nullptr);
        cluster_ = scratch;
        work_ = test::tempDir("work");
        // One port pair per test, so ctest -j runs them side by side.
        port_ = 16817 + 2 * int(std::hash<std::string>{}(info->name()) % 500);
        env_ = "BTF_SLURM_PORT=" + std::to_string(port_) +
               " SLURM_CONF=" + (cluster_ / "slurm.conf").string() + " ";
        started_ = test::runCommand(env_ + kCluster + " start " + cluster_.string(), &log_) == 0;
        ASSERT_TRUE(started_) << log_;
    }
    void TearDown() override {
        if (!started_) return;
        run(env_ + kCluster + " stop " + cluster_.string());
        // No daemon of this cluster is left (pids from its pid files, which stop removes only
        // once every process is gone).
        for (const char* pid : {"munged.pid", "slurmctld.pid", "slurmd.pid"})
            EXPECT_FALSE(fs::exists(cluster_ / pid)) << pid;
        // The daemons' logs stay with the test's files.
        for (const char* log : {"slurmctld.log", "slurmd.log", "munged.log"})
            fs::copy_file(cluster_ / log, work_ / log, fs::copy_options::overwrite_existing);
        fs::remove_all(cluster_);
    }

    // submit.sh ARGS; returns its output ("array ID" [+ "merge ID"]).
    std::string submit(const std::string& args, const std::string& settings = kSmall) {
        return run(env_ + kSubmit + " " + args + " --btf-synth " +
                   test::binPath("btf-synth").string() + " " + settings);
    }
    // Until the queue is empty (at most `seconds`).
    void waitForQueue(int seconds = 240) {
        for (int i = 0; i < seconds * 2; ++i) {
            std::string out;
            test::runCommand(env_ + "squeue -h", &out);
            if (out.empty()) return;
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
        }
        ADD_FAILURE() << "the queue did not drain in " << seconds << " s";
    }
    // The single-process package of `scene` (btf-synth SCENE -o).
    fs::path reference(const std::string& scene, const std::string& settings = kSmall) {
        const fs::path out = work_ / ("reference_" + scene + ".btf.exr");
        run(test::binPath("btf-synth").string() + " " + kScenes + scene + ".json -o " +
            out.string() + " -q " + settings);
        return out;
    }
    static std::vector<std::string> hidden(const fs::path& dir) {
        std::vector<std::string> names;
        for (const auto& entry : fs::recursive_directory_iterator(dir))
            if (entry.path().filename().string()[0] == '.') names.push_back(entry.path().string());
        return names;
    }

    fs::path cluster_, work_;
    int port_ = 0;
    std::string env_, log_;
    bool started_ = false;
};

TEST_F(Slurm, JobArrayOfThreeScenes) {
    const fs::path out = work_ / "out";
    const std::string ids = submit(kScenes + "plane.json " + kScenes + "stones.json " + kScenes +
                                   "vgroove.json -o " + out.string());
    EXPECT_NE(ids.find("array "), std::string::npos) << ids;
    EXPECT_EQ(ids.find("merge "), std::string::npos) << ids;  // nothing split, nothing to merge
    waitForQueue();
    for (const char* scene : {"plane", "stones", "vgroove"}) {
        EXPECT_EQ(
            test::packageDifference(reference(scene), out / (std::string(scene) + ".btf.exr")), "")
            << scene;
    }
    for (int task = 0; task < 3; ++task)
        EXPECT_TRUE(fs::exists(out / ("batch.task-" + std::to_string(task) + ".json"))) << task;
    int logs = 0;
    for (const auto& entry : fs::directory_iterator(out / "logs")) logs += entry.is_regular_file();
    EXPECT_EQ(logs, 3);  // one per task
    EXPECT_EQ(hidden(out), std::vector<std::string>{});
}

TEST_F(Slurm, OneSceneSplitFourWaysAndMerged) {
    const fs::path out = work_ / "out";
    const std::string ids = submit(kScenes + "stones.json -o " + out.string() + " --split 4");
    EXPECT_NE(ids.find("merge "), std::string::npos) << ids;
    waitForQueue();
    EXPECT_EQ(test::packageDifference(reference("stones"), out / "stones.btf.exr"), "");
    EXPECT_TRUE(fs::exists(out / "batch.json"));  // written by the merge job
    EXPECT_EQ(test::rawParts(out / "parts"), 0);
    EXPECT_EQ(hidden(out), std::vector<std::string>{});
}

TEST_F(Slurm, KilledTaskResubmittedEndsBitIdentical) {
    // R = 32 at 2 spp: a slice traces for seconds, long enough to be killed in the middle.
    const std::string slow = "--set btf.resolution=32 --set height.size=64 --set btf.spp=2";
    const fs::path out = work_ / "out";
    const std::string args = kScenes + "stones.json -o " + out.string() + " --split 2";
    submit(args, slow);
    // Wait for task 0 to run, then kill -9 its btf-synth.
    // "[-]" keeps the pattern from matching the shell that runs pgrep.
    const std::string find = "pgrep -o -f -- '" + out.string() + " .*[-]-task 0/2'";
    std::string pid;
    for (int i = 0; i < 240 && pid.empty(); ++i) {
        test::runCommand(find, &pid);
        if (pid.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    ASSERT_FALSE(pid.empty()) << "task 0 never ran";
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    run("kill -9 " + pid.substr(0, pid.find('\n')));
    waitForQueue();  // the merge job's dependency can no longer be met: Slurm cancels it
    EXPECT_FALSE(fs::exists(out / "stones.btf.exr"));

    submit(args, slow);  // the same command again: only the missing slice and the merge run
    waitForQueue();
    EXPECT_EQ(test::packageDifference(reference("stones", slow), out / "stones.btf.exr"), "");
    EXPECT_EQ(hidden(out), std::vector<std::string>{});
    EXPECT_EQ(test::rawParts(out / "parts"), 0);
}

}  // namespace
}  // namespace btf
