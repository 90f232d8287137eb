// Running the `hrad` executable from CLI tests: a scratch folder, a blocking
// run with captured output, and a child process that can be signalled.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace hrad::testing {

namespace fs = std::filesystem;

inline std::string readBytes(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

/// A fresh folder under the temporary directory, named after the test.
inline fs::path scratchFolder(const std::string& prefix) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const fs::path dir = fs::temp_directory_path() /
                         (prefix + "-" + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

/// hrad started in `cwd` with `args`; stdout and stderr go to files in `cwd`.
class HradProcess {
  public:
    HradProcess(const fs::path& cwd, const std::vector<std::string>& args) : cwd_(cwd) {
        pid_ = ::fork();
        if (pid_ == 0) {
            // Default signal handling even if the test runner ignores or
            // blocks signals (as a shell does for background jobs).
            ::signal(SIGINT, SIG_DFL);
            ::signal(SIGTERM, SIG_DFL);
            sigset_t none;
            sigemptyset(&none);
            ::sigprocmask(SIG_SETMASK, &none, nullptr);
            if (::chdir(cwd.c_str()) != 0) ::_exit(127);
            const int o = ::open(".stdout", O_WRONLY | O_CREAT | O_TRUNC, 0644);
            const int e = ::open(".stderr", O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (o < 0 || e < 0) ::_exit(127);
            ::dup2(o, STDOUT_FILENO);
            ::dup2(e, STDERR_FILENO);
            std::vector<char*> argv;
            static std::string exe = HRAD_CLI;
            argv.push_back(exe.data());
            std::vector<std::string> copy = args;
            for (std::string& a : copy) argv.push_back(a.data());
            argv.push_back(nullptr);
            ::execv(exe.c_str(), argv.data());
            ::_exit(127);
        }
    }
    ~HradProcess() {
        if (pid_ > 0 && !done_) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, nullptr, 0);
        }
    }
    HradProcess(const HradProcess&) = delete;
    HradProcess& operator=(const HradProcess&) = delete;

    pid_t pid() const { return pid_; }
    bool running() {
        if (done_) return false;
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {
            done_ = true;
            status_ = status;
        }
        return !done_;
    }
    void signal(int sig) { ::kill(pid_, sig); }
    /// Wait up to `timeout` for the exit; false if it is still running.
    bool wait(std::chrono::seconds timeout) {
        const auto end = std::chrono::steady_clock::now() + timeout;
        while (running()) {
            if (std::chrono::steady_clock::now() > end) return false;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        return true;
    }
    int status() const { return status_; }
    std::string err() const { return readBytes(cwd_ / ".stderr"); }

  private:
    fs::path cwd_;
    pid_t pid_ = -1;
    bool done_ = false;
    int status_ = 0;
};

/// Run hrad to completion; the exit code, or -1 if it did not exit normally.
inline int runHrad(const fs::path& cwd, const std::vector<std::string>& args,
                   std::string* err = nullptr) {
    HradProcess p(cwd, args);
    if (!p.wait(std::chrono::seconds(600))) return -1;
    if (err) *err = p.err();
    return WIFEXITED(p.status()) ? WEXITSTATUS(p.status()) : -1;
}

}  // namespace hrad::testing
