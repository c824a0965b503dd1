#pragma once
// A test fixture that runs programs — the windfx binary, OpenVDB's command-line tools — in a fresh
// work folder of its own, capturing stdout, stderr and the exit code.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/file_contents.h"

namespace windfx::test {

struct CommandResult {
    int exitCode;
    std::string out, err;
};

class WorkFolderTest : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir =
            std::filesystem::temp_directory_path() /
            ("windfx_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name()) + "_" +
             std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::remove_all(mDir);
        std::filesystem::create_directories(mDir / "work");
    }
    void TearDown() override { std::filesystem::remove_all(mDir); }

    /// Runs a shell command line in the work folder.
    CommandResult runProgram(const std::string& commandLine)
    {
        const std::string command = "cd '" + work().string() + "' && " + commandLine + " > '" +
                                    (mDir / "out.txt").string() + "' 2> '" + (mDir / "err.txt").string() + "'";
        const int status = std::system(command.c_str());
        return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, fileContents(mDir / "out.txt"),
                fileContents(mDir / "err.txt")};
    }
    CommandResult windfx(const std::string& args) { return runProgram("'" WINDFX_BINARY "' " + args); }
    std::filesystem::path work() const { return mDir / "work"; }

    std::filesystem::path mDir;
};

}  // namespace windfx::test
