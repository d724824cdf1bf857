#include "batch_resume.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "file/read_file.hpp"

namespace texgraph::cli {

namespace fs = std::filesystem;

namespace {

constexpr uint64_t kFnvOffset = 14695981039346656037ull, kFnvPrime = 1099511628211ull;

void fnv(uint64_t& h, const char* data, size_t n) {
    for (size_t i = 0; i < n; ++i) {
        h ^= static_cast<unsigned char>(data[i]);
        h *= kFnvPrime;
    }
}

void fnv(uint64_t& h, const std::string& s) { fnv(h, s.data(), s.size() + 1); }  // with its '\0'

}  // namespace

std::string content_hash(const std::vector<std::string>& files) {
    uint64_t h = kFnvOffset;
    for (const auto& path : files) {
        fnv(h, path);
        std::error_code ec;
        const auto size = fs::is_regular_file(path, ec) ? fs::file_size(path, ec) : 0;
        std::ifstream in(path, std::ios::binary);
        if (ec || !in) {
            fnv(h, std::string("missing"));
            continue;
        }
        fnv(h, std::to_string(size));
        char buf[1 << 16];
        while (in.read(buf, sizeof buf) || in.gcount() > 0) fnv(h, buf, static_cast<size_t>(in.gcount()));
    }
    char text[32];
    std::snprintf(text, sizeof text, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
    return text;
}

bool read_report_records(const std::string& path, std::map<size_t, Json>& records, std::string& error) {
    records.clear();
    std::error_code ec;
    if (!fs::exists(path, ec)) return true;
    FileReadFailure failure;
    const auto text = read_file(path, std::uintmax_t{1} << 30, failure);
    if (!text) {
        error = path + ": cannot read the report";
        return false;
    }
    Json report;
    try {
        report = Json::parse(*text);
    } catch (const Json::parse_error& e) {
        error = path + ": not a texgraph report (" + e.what() + ")";
        return false;
    }
    if (!report.is_object() || report.value("texgraph_report", 0) != 1 || !report.contains("jobs") ||
        !report["jobs"].is_array()) {
        error = path + ": not a texgraph report (no \"texgraph_report\": 1 and \"jobs\")";
        return false;
    }
    for (auto& job : report["jobs"]) {
        if (!job.is_object() || !job.contains("job") || !job["job"].is_number_unsigned()) {
            error = path + ": a job without a \"job\" number: not a texgraph batch report";
            return false;
        }
        const size_t k = job["job"].get<size_t>();
        records[k] = std::move(job);
    }
    return true;
}

std::optional<std::string> rebake_reason(const Json* old, const std::string& command) {
    if (!old) return "not in the earlier report";
    auto text = [&](const char* key) {
        const auto it = old->find(key);
        return it != old->end() && it->is_string() ? it->get<std::string>() : std::string();
    };
    if (text("status") != "ok") return "it failed in the earlier run";
    if (text("texgraph_version").empty() || text("graph_hash").empty())
        return "the earlier record has no texgraph version or graph hash";
    if (text("texgraph_version") != kTexgraphVersion)
        return "the earlier run was texgraph " + text("texgraph_version") + ", this is " + kTexgraphVersion;
    if (text("command") != command) return "its fields changed (earlier: " + text("command") + ")";
    const auto files = old->find("files");
    if (files == old->end() || !files->is_array() || files->empty())
        return "the earlier record lists no files";
    for (const auto& f : *files) {
        const std::string path = f.value("path", std::string());
        std::error_code ec;
        const auto bytes = fs::file_size(path, ec);
        if (ec) return path + " is missing";
        if (!f.contains("bytes") || !f["bytes"].is_number_unsigned() || f["bytes"].get<uintmax_t>() != bytes)
            return path + " is not the size the earlier run wrote";
    }
    std::vector<std::string> inputs = {text("graph")};
    if (const auto in = old->find("input_files"); in != old->end() && in->is_array())
        for (const auto& p : *in)
            if (p.is_string()) inputs.push_back(p.get<std::string>());
    if (content_hash(inputs) != text("graph_hash")) return "the graph or a file it reads changed";
    return std::nullopt;
}

std::optional<std::vector<size_t>> parse_job_list(const std::string& text) {
    std::vector<size_t> jobs;
    auto number = [](const std::string& t, size_t& v) {
        if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) return false;
        v = std::stoul(t);
        return true;
    };
    size_t start = 0;
    while (start <= text.size()) {
        const size_t comma = std::min(text.find(',', start), text.size());
        const std::string part = text.substr(start, comma - start);
        const size_t dash = part.find('-');
        size_t a = 0, b = 0;
        if (dash == std::string::npos) {
            if (!number(part, a)) return std::nullopt;
            b = a;
        } else if (!number(part.substr(0, dash), a) || !number(part.substr(dash + 1), b) || b < a) {
            return std::nullopt;
        }
        if (b - a >= 1000000) return std::nullopt;
        for (size_t k = a; k <= b; ++k) jobs.push_back(k);
        start = comma + 1;
    }
    std::sort(jobs.begin(), jobs.end());
    jobs.erase(std::unique(jobs.begin(), jobs.end()), jobs.end());
    return jobs;
}

std::string job_list_text(const std::vector<size_t>& jobs) {
    std::string s;
    for (size_t i = 0; i < jobs.size();) {
        size_t j = i;
        while (j + 1 < jobs.size() && jobs[j + 1] == jobs[j] + 1) ++j;
        if (!s.empty()) s += ",";
        s += std::to_string(jobs[i]);
        if (j > i) s += (j == i + 1 ? "," : "-") + std::to_string(jobs[j]);
        i = j + 1;
    }
    return s;
}

}  // namespace texgraph::cli
