// Loading the configuration (config.hpp): one bounded YAML document with unique keys, read
// and checked after the schema (sections.cpp), and the calibration file it may name.
#include "dexmon/config/config.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <sstream>

#include "dexmon/util/file_read.hpp"

namespace dexmon {
namespace {

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// yaml-cpp keeps both entries of a mapping whose key repeats, and node[key] finds the first:
// a second `c_r:` would be ignored without a word. Every mapping of the document is walked
// once for repeated keys (aliases included, at most kMaxNodes nodes and kMaxDepth levels: an
// alias can refer to itself or expand exponentially).
class UniqueKeys {
public:
    explicit UniqueKeys(const std::string& file) : file_(file) {}
    void walk(const YAML::Node& n, const std::string& path, int depth = 0);

private:
    static constexpr int kMaxDepth = 32;
    static constexpr long kMaxNodes = 100000;
    [[noreturn]] void fail(const YAML::Node& at, const std::string& path, const std::string& msg)
    {
        std::string where = file_;
        if (at.IsDefined() && at.Mark().line >= 0) where += ":" + std::to_string(at.Mark().line + 1);
        throw ConfigError(where + ": " + path + ": " + msg);
    }
    const std::string& file_;
    long nodes_ = 0;
};

void UniqueKeys::walk(const YAML::Node& n, const std::string& path, int depth)
{
    if (++nodes_ > kMaxNodes) fail(n, path, "more than " + std::to_string(kMaxNodes) + " nodes (aliases expanded)");
    if (depth > kMaxDepth) fail(n, path, "nested more than " + std::to_string(kMaxDepth) + " levels");
    if (n.IsSequence()) {
        for (size_t i = 0; i < n.size(); ++i) walk(n[i], path + "[" + std::to_string(i) + "]", depth + 1);
        return;
    }
    if (!n.IsMap()) return;
    std::map<std::string, int> seen; // key -> its 1-based line
    for (const auto& kv : n) {
        if (!kv.first.IsScalar()) fail(kv.first, path.empty() ? "(top level)" : path, "a key must be a plain name");
        const std::string& k = kv.first.Scalar();
        const auto ins = seen.emplace(k, kv.first.Mark().line + 1);
        if (!ins.second)
            fail(kv.first, join(path, k), "duplicate key (first at line " + std::to_string(ins.first->second) + ")");
        walk(kv.second, join(path, k), depth + 1);
    }
}

struct DocumentMarks : YAML::EventHandler {
    struct Doc {
        YAML::Mark start, node;
        bool has_node = false;
    };
    std::vector<Doc> docs;
    void OnDocumentStart(const YAML::Mark& m) override { docs.push_back({m, m, false}); }
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
    void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
    void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string&) override { node(m); }
    void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override
    {
        node(m);
    }
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override
    {
        node(m);
    }
    void OnMapEnd() override {}

private:
    void node(const YAML::Mark& m)
    {
        if (!docs.empty() && !docs.back().has_node) docs.back().node = m, docs.back().has_node = true;
    }
};

// The text holds at most one document. The documents are counted with the parser, two at most:
// yaml-cpp 0.7's LoadAll repeats forever when a token starts no node (a stray ',' or ']' at the
// top), for its parser then returns the same empty document at the same place on every call
// (jbeder/yaml-cpp#1319). Here a second document where the first began is that syntax error.
void check_one_document(const std::string& path, const std::string& text)
{
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentMarks marks;
    if (!parser.HandleNextDocument(marks) || !parser.HandleNextDocument(marks)) return;
    const DocumentMarks::Doc& first = marks.docs.front();
    const DocumentMarks::Doc& second = marks.docs.back();
    if (second.start.pos == first.start.pos) {
        const size_t at = size_t(std::max(0, second.start.pos));
        const std::string what = at < text.size() ? "'" + text.substr(at, 1) + "'" : "end of text";
        throw ConfigError(path + ":" + std::to_string(second.start.line + 1) + ": YAML syntax: " + what +
                          " at column " + std::to_string(second.start.column + 1) + " starts no value");
    }
    const int line = second.node.line >= 0 ? second.node.line + 1 : 0;
    throw ConfigError(path + (line ? ":" + std::to_string(line) : std::string()) +
                      ": a second YAML document (after '---'): the configuration is one document");
}

// One YAML document, read whole and bounded first (a regular file of at most 1 MiB:

// One YAML document, read whole and bounded first (a regular file of at most 1 MiB:
// YAML::LoadFile reads any stream to its end, /dev/zero forever), its keys unique.
YAML::Node load_document(const std::string& path)
{
    const std::string text = util::read_regular<ConfigError>(path, util::kYaml);
    YAML::Node root;
    try {
        check_one_document(path, text);
        root = YAML::Load(text);
    } catch (const YAML::DeepRecursion& e) { // yaml-cpp's own guard, whose message is "bad file"
        throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) +
                          ": YAML syntax: nesting reaches the parser's limit of " + std::to_string(e.depth()) +
                          " levels");
    } catch (const YAML::Exception& e) {
        throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
    }
    try {
        UniqueKeys(path).walk(root, "");
    } catch (const YAML::Exception& e) {
        throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
    return root;
}

// A `dexmon calibrate` file: c_v_m3, coulomb_nm, torque_constant_nm_a (each optional) replace
// the actuators' and the friction's lists; checked against its own lines, so a message names it.
const config::Section& calibration_schema()
{
    static const config::Section s = [] {
        config::Section c;
        c.doc = "a dexmon calibrate file";
        c.at = [](void* p, const std::string&) { return p; };
        c.fields = {config::row("c_v_m3", config::member_in<Config, &Config::actuators, &ActuatorsConfig::c_v_m3>(),
                                {0, 10}, "m^3", "Couette coefficient per joint")
                        .opt(),
                    config::row("coulomb_nm",
                                config::member_in<Config, &Config::friction, &FrictionConfig::coulomb_nm>(), {0, 10000},
                                "N m", "seal friction per joint")
                        .opt(),
                    config::row("torque_constant_nm_a",
                                config::member_in<Config, &Config::actuators, &ActuatorsConfig::torque_constant_nm_a>(),
                                {0, 100, true}, "N m/A", "motor torque constant per joint")
                        .opt()};
        return c;
    }();
    return s;
}

void load_calibration(Config& cfg)
{
    const std::string& path = cfg.calibration_path;
    const YAML::Node cal = load_document(path);
    std::map<std::string, int> lines;
    config::read(calibration_schema(), cal, &cfg, path, lines);
    config::check(calibration_schema(), &cfg, path, lines);
}

} // namespace

Config load_config(const std::string& yaml_path)
{
    Config cfg;
    cfg.source_path = yaml_path;
    const YAML::Node root = load_document(yaml_path);
    config::read(schema(), root, &cfg, yaml_path, cfg.field_lines);
    if (!cfg.calibration_path.empty()) load_calibration(cfg);
    validate(cfg);
    return cfg;
}

void validate(const Config& cfg) { config::check(schema(), &cfg, cfg.source_path, cfg.field_lines); }

const char* to_string(ViscositySource s) { return s == ViscositySource::table ? "table" : "measured"; }

} // namespace dexmon
