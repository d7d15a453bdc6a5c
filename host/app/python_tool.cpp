// dexmon's Python helpers run from the CLI (python_tool.hpp).
#include "python_tool.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "dexmon/config/install_paths.hpp"

namespace dexmon {
namespace {

bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

} // namespace

std::string find_share(const std::string& name, const std::string& tree)
{
    if (const char* env = std::getenv("DEXMON_SHARE")) {
        const std::string p = std::string(env) + "/" + name;
        return exists(p) ? p : "";
    }
    const std::string bin = install::bin_dir();
    for (const std::string& c : {bin + "/../share/dexmon/" + name, bin + "/" + tree})
        if (exists(c)) return c;
    return "";
}

int run_python_tool(const char* who, const std::string& script_name, const std::string& python,
                    const std::vector<std::string>& args)
{
    const std::string bin = install::bin_dir();
    const std::string script = find_share(script_name, "../../../tools/" + script_name);
    std::string py = python;
    if (py.empty() && std::getenv("DEXMON_PYTHON")) py = std::getenv("DEXMON_PYTHON");
    if (py.empty() && exists(bin + "/../../venv/bin/python")) py = bin + "/../../venv/bin/python";
    if (py.empty()) py = exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    if (script.empty()) {
        std::fprintf(stderr, "%s: %s not found (in $DEXMON_SHARE, %s/../share/dexmon or the source tree)\n", who,
                     script_name.c_str(), bin.c_str());
        return 1;
    }
    std::vector<char*> argv{const_cast<char*>(py.c_str()), const_cast<char*>(script.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::fflush(stdout);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::execvp(py.c_str(), argv.data());
        std::fprintf(stderr, "%s: cannot run %s: %s\n", who, py.c_str(), std::strerror(errno));
        ::_exit(127);
    }
    int status = 0;
    if (pid < 0 || ::waitpid(pid, &status, 0) < 0) {
        std::fprintf(stderr, "%s: cannot run %s: %s\n", who, py.c_str(), std::strerror(errno));
        return 1;
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) != 127) return WEXITSTATUS(status);
    if (WIFSIGNALED(status))
        std::fprintf(stderr, "%s: %s %s died of signal %d\n", who, py.c_str(), script.c_str(), WTERMSIG(status));
    return 1;
}

} // namespace dexmon
