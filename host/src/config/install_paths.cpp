// Where dexmon's programs find their files (install_paths.hpp).
#include "dexmon/config/install_paths.hpp"

#include <sys/stat.h>
#include <unistd.h>

namespace dexmon::install {
namespace {

// The path without its last component: "/usr/bin" -> "/usr", "/usr" -> "" (the root).
std::string parent(const std::string& p)
{
    const size_t slash = p.find_last_of('/');
    return slash == std::string::npos ? "." : p.substr(0, slash);
}

std::string base(const std::string& p) { return p.substr(p.find_last_of('/') + 1); }

} // namespace

std::string bin_dir()
{
    char buf[4096];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return ".";
    buf[n] = 0;
    return parent(buf);
}

bool installed(const std::string& bin_dir)
{
    struct stat st {};
    return ::stat((bin_dir + "/../share/dexmon").c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string config_path(const std::string& bin_dir, bool installed)
{
    if (!installed) return parent(parent(parent(bin_dir))) + "/host/config/deepsea_arm.yaml";
    const std::string prefix = parent(bin_dir);
    const std::string sysconfdir = base(prefix) == "usr" ? parent(prefix) + "/etc" : prefix + "/etc";
    return sysconfdir + "/dexmon/dexmon.yaml";
}

std::string default_config()
{
    const std::string bin = bin_dir();
    return config_path(bin, installed(bin));
}

} // namespace dexmon::install
