#pragma once
// `--report report.json`: a machine-readable account of a bake, for pipelines.
//
//   {"texgraph_report": 1,
//    "jobs": [{"graph": ..., "status": "ok" | "failed", "exit_code": 0, "seconds": ...,
//              "files": [{"path": ..., "bytes": ..., "format": "PNG", ...}], ...}]}
//
// One job per bake; a command that runs several bakes in one process (texgraph batch)
// writes one job per bake, and its own members (e.g. "batch") before "jobs". The report is written atomically
// (a temporary file renamed into place), after the bake's files are in place, so that "bytes" are the sizes
// on disk; a failed bake writes its report too, with "status": "failed", its exit code and its error
// messages.

#include <iostream>
#include <nlohmann/json.hpp>
#include <streambuf>
#include <string>

namespace texgraph::cli {

/// JSON that keeps its keys in the order they were added ("texgraph_report" first).
using Json = nlohmann::ordered_json;

/// Copies everything written to std::cerr (while it lives) into a string, and still prints
/// it: a report carries the bake's messages without each print site knowing about it.
class StderrCapture : public std::streambuf {
public:
    StderrCapture();
    ~StderrCapture() override;
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;
    const std::string& text() const { return m_text; }

protected:
    int overflow(int c) override;
    std::streamsize xsputn(const char* s, std::streamsize n) override;
    int sync() override;

private:
    std::streambuf* m_original;
    std::string m_text;
};

/// The lines of captured stderr text: "errors" (lines with ": error: "), "messages" (all).
void add_messages(Json& job, const std::string& captured);

/// Adds the size on disk ("bytes", null when the file is missing) to each of every job's
/// "files", then writes {"texgraph_report": 1, ...extra's members, "jobs": jobs} to `path`
/// atomically. False (error set) when it cannot be written.
bool write_report(const std::string& path, Json jobs, const Json& extra, std::string& error);

}  // namespace texgraph::cli
