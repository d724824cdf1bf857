#include "report.hpp"

#include <filesystem>
#include <sstream>

#include "image/image_io.hpp"

namespace texgraph::cli {

StderrCapture::StderrCapture() : m_original(std::cerr.rdbuf(this)) {}

StderrCapture::~StderrCapture() { std::cerr.rdbuf(m_original); }

int StderrCapture::overflow(int c) {
    if (c == traits_type::eof()) return traits_type::not_eof(c);
    m_text += static_cast<char>(c);
    return m_original->sputc(static_cast<char>(c));
}

std::streamsize StderrCapture::xsputn(const char* s, std::streamsize n) {
    m_text.append(s, static_cast<size_t>(n));
    return m_original->sputn(s, n);
}

int StderrCapture::sync() { return m_original->pubsync(); }

void add_messages(Json& job, const std::string& captured) {
    Json errors = Json::array(), messages = Json::array();
    std::istringstream lines(captured);
    for (std::string line; std::getline(lines, line);) {
        if (line.empty()) continue;
        if (line.find(": error: ") != std::string::npos) errors.push_back(line);
        messages.push_back(line);
    }
    job["errors"] = errors;
    job["messages"] = messages;
}

bool write_report(const std::string& path, Json jobs, const Json& extra, std::string& error) {
    namespace fs = std::filesystem;
    for (auto& job : jobs)
        for (auto& f : job["files"]) {
            std::error_code ec;
            const auto bytes = fs::file_size(f["path"].get<std::string>(), ec);
            f["bytes"] = ec ? Json(nullptr) : Json(bytes);
        }
    Json report = {{"texgraph_report", 1}};
    for (const auto& [key, value] : extra.items()) report[key] = value;
    report["jobs"] = std::move(jobs);
    std::error_code ec;
    if (const fs::path parent = fs::path(path).parent_path(); !parent.empty())
        fs::create_directories(parent, ec);
    WriteTransaction t;
    return t.write_text(report.dump(2) + "\n", path, error) && t.commit(error);
}

}  // namespace texgraph::cli
